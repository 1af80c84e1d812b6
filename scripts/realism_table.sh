#!/usr/bin/env bash
# The synthetic sets' realism table (README, "Synthetic data"): SIFT + the geometric solver on
# seeded `uafusion synth` sets, per preset and motion type, and on 200 indoor pairs by texture.
#   scripts/realism_table.sh [BUILD_DIR] [OUT_DIR] [PAIRS_MIX]
set -euo pipefail
BUILD=${1:-build}
OUT=${2:-realism}
PAIRS=${3:-400}
mkdir -p "$OUT"
"$BUILD/uafusion" synth --out "$OUT/mix" --pairs "$PAIRS" --preset mix --motion mix --seed 7 \
  --no-depth --quiet
"$BUILD/uafusion" eval --pairs "$OUT/mix/pairs_with_gt.txt" --method geometric,opencv \
  --group-by preset,motion --out "$OUT/mix.jsonl" --report-md "$OUT/mix.md" \
  --report-csv "$OUT/mix.csv" --quiet > /dev/null
"$BUILD/uafusion" eval --pairs "$OUT/mix/pairs_with_gt.txt" --group-by preset,texture \
  --report-md "$OUT/mix_texture.md" --quiet > /dev/null
"$BUILD/uafusion" synth --out "$OUT/indoor" --pairs 200 --preset indoor --motion general \
  --seed 100 --no-depth --quiet
"$BUILD/uafusion" eval --pairs "$OUT/indoor/pairs_with_gt.txt" --group-by texture \
  --report-md "$OUT/indoor.md" --quiet > /dev/null
for t in mix mix_texture indoor; do echo "## $t"; cat "$OUT/$t.md"; done
