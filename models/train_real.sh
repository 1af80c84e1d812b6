#!/usr/bin/env bash
# Stage 2 of the learned half: fine-tunes a stage-1 model (models/train_corr.sh) on real posed
# sequences, pairing frames at several gaps. SEQ is ../shared/data/sequences (or any folder of
# the same layout). Training pairs: kitti07 and dtu_scan37; validation: dtu_scan24's
# pairs_with_gt.txt. 7scenes_redkitchen is left out of training, so that its pairs stay a
# held-out real set (calibrate is fitted on one half of it). Resumable like the other recipes.
#   models/train_real.sh INIT_MODEL [SEQ] [BUILD_DIR] [WORK_DIR] [CONFIG]
set -euo pipefail
INIT="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
SEQ="$(cd "${2:-../shared/data/sequences}" && pwd)"
BUILD=${3:-build}
WORK=${4:-runs/real}
CONFIG=${5:-$(dirname "$0")/corr8_config.json}
CONFIG="$(cd "$(dirname "$CONFIG")" && pwd)/$(basename "$CONFIG")"
BIN="$(cd "$BUILD" && pwd)/uafusion"
DTU_K=2892.331:2883.176:823.205:619.070
mkdir -p "$WORK" && cd "$WORK"
prep() {  # OUT SPEC: one cache a spec, resumable (prepare continues from OUT.parts/)
  [[ -f "$1" ]] || "$BIN" prepare --dataset "$2" --out "$1" --width 128 --height 96 --quiet
}
parts=()
for gap in 1 2 4 6 8; do
  prep kitti07_g$gap.h5 "kitti:$SEQ/kitti07/sequences/07,gap=$gap,stride=2"
  parts+=(kitti07_g$gap.h5)
done
for gap in 1 2 3; do
  prep dtu37_g$gap.h5 "tum:$SEQ/dtu_scan37,gap=$gap,stride=1,K=$DTU_K"
  parts+=(dtu37_g$gap.h5)
done
[[ -f train.h5 ]] || "$BIN" prepare --merge --concatenate --out train.h5 "${parts[@]}"
prep val.h5 "pairs:$SEQ/dtu_scan24/pairs_with_gt.txt"
RESUME=()
[[ -f run/checkpoint.pt ]] && RESUME=(--resume)
"$BIN" train --train train.h5 --val val.h5 --out run --config "$CONFIG" --init "$INIT" \
  --epochs 8 --lr 0.0002 --quiet "${RESUME[@]}"
echo "model: $WORK/run/model.pt"
