#!/usr/bin/env bash
# Stage 1 of the learned half at scale: a correspondence-level network (no ResNet: the samples have
# no images) trained on samples from `uafusion gencorr`, each solved by the real geometric solver,
# with models/corr_config.json (or CONFIG: models/corr8_config.json is the weighted eight-point
# head, models/both8_config.json both heads). Resumable: run the same command again after a kill;
# gencorr continues from OUT.parts/ and train from run/checkpoint.pt. INIT: start from that model's
# weights (train --init; both8 from the corr8 model).
#   models/train_corr.sh [BUILD_DIR] [WORK_DIR] [TRAIN_SAMPLES] [CONFIG] [INIT]
set -euo pipefail
BUILD=${1:-build}
WORK=${2:-runs/corr}
COUNT=${3:-16000}
BIN="$(cd "$BUILD" && pwd)/uafusion"
CONFIG="$(cd "$(dirname "$0")" && pwd)/corr_config.json"
[[ $# -ge 4 ]] && CONFIG="$(cd "$(dirname "$4")" && pwd)/$(basename "$4")"
INIT=()
[[ $# -ge 5 ]] && INIT=(--init "$(cd "$(dirname "$5")" && pwd)/$(basename "$5")")
mkdir -p "$WORK" && cd "$WORK"
# Train and validation samples from disjoint seeds (every sample is its own scene).
"$BIN" gencorr --out val.h5 --count 800 --seed 2000 --quiet
"$BIN" gencorr --out train.h5 --count "$COUNT" --seed 1000 --quiet
RESUME=()
[[ -f run/checkpoint.pt ]] && RESUME=(--resume) && INIT=()
"$BIN" train --train train.h5 --val val.h5 --out run --config "$CONFIG" --quiet "${RESUME[@]}" \
  "${INIT[@]}"
echo "model: $WORK/run/model.pt"
