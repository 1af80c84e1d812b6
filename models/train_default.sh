#!/usr/bin/env bash
# Reproduces models/uafusion_default.pt from nothing but this project: renders the sets, builds
# the training caches, trains with models/default_config.json, and evaluates on the test set.
#   models/train_default.sh [BUILD_DIR] [WORK_DIR]
set -euo pipefail
BUILD=${1:-build}
WORK=${2:-runs/default}
BIN="$(cd "$BUILD" && pwd)/uafusion"
CONFIG="$(cd "$(dirname "$0")" && pwd)/default_config.json"
mkdir -p "$WORK" && cd "$WORK"
# Train, validation and test sets from disjoint seeds: every pair is its own scene, so the split is
# by scene. 320x240 keeps SIFT fast on 2 cores; the network reads 128x96.
"$BIN" synth --out train --pairs 2400 --preset mix --motion mix --seed 1000 --width 320 --height 240 --no-depth --quiet
"$BIN" synth --out val --pairs 300 --preset mix --motion mix --seed 2000 --width 320 --height 240 --no-depth --quiet
"$BIN" synth --out test --pairs 400 --preset mix --motion mix --seed 3000 --width 320 --height 240 --no-depth --quiet
# The shipped model's caches were built with Ceres' BA (the default before 2026-12-18), when a
# BA at its iteration cap failed the pair, with MAGSAC++ (the default before 2026-12-24) and
# without the a-contrario test of the consensus (2026-12-24): these flags keep the geometry the
# network was trained and calibrated on (theta_g and the first-order lambda_g), and so its
# parameters and sigma scales. The corrected sigma stored beside them (the caches' covariance_g,
# the calibration's report) follows the shipped sigma correction; for those bytes too, add
# --sigma-correction with `git show 3a4e581:models/geometric_sigma.json`.
OLD_BA="--ba-solver ceres --unconverged-ba-fails --ransac magsac --max-log10-nfa 1e9"
"$BIN" prepare --pairs train/pairs_with_gt.txt --out train.h5 --width 128 --height 96 $OLD_BA --quiet
"$BIN" prepare --pairs val/pairs_with_gt.txt --out val.h5 --width 128 --height 96 $OLD_BA --quiet
"$BIN" prepare --pairs test/pairs_with_gt.txt --out test.h5 --width 128 --height 96 $OLD_BA --quiet  # for ablate
"$BIN" train --train train.h5 --val val.h5 --out run --config "$CONFIG"
# The network's sigma, calibrated on the validation pairs (half fitted, half reported): its scale
# alone; geometry's sigma has its own correction (models/geometric_sigma.json).
"$BIN" calibrate --pairs val/pairs_with_gt.txt --branches dnn --model run/model.pt \
  --out run/model_calibrated.pt $OLD_BA --quiet
"$BIN" eval --pairs test/pairs_with_gt.txt --method geometric,dnn,fused --model run/model_calibrated.pt \
  --group-by preset --out test.jsonl --report-md test.md --report-csv test.csv --quiet
echo "model: $WORK/run/model_calibrated.pt (copy it to models/uafusion_default.pt to ship it)"
