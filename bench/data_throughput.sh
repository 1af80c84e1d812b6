#!/usr/bin/env bash
# Data throughput and memory: `uafusion synth` at 640x480 and at 256x192, then `uafusion prepare`
# on the 640x480 set, each timed over the whole command, with its peak RSS. The baseline, in the
# same run, is `uafusion eval` (the same front end and solver, one thread, no cache): prepare's
# ratio to it shows what threading gains and what writing the cache costs.
#   bench/data_throughput.sh [BUILD_DIR] [PAIRS] [THREADS]
set -euo pipefail
BUILD=${1:-build}
PAIRS=${2:-40}
THREADS=${3:-2}
BIN="$BUILD/uafusion"
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

# Runs a command, prints its wall seconds and peak RSS (MiB) as "SECONDS RSS".
measure() {
  /usr/bin/time -f "%e %M" -o "$WORK/time.txt" "$@" > /dev/null 2>&1
  awk '{printf "%s %.0f\n", $1, $2 / 1024}' "$WORK/time.txt"
}
rate() { awk -v n="$1" -v s="$2" 'BEGIN { printf "%.2f", n / s }'; }

echo "pairs=$PAIRS threads=$THREADS ($(nproc) cores)"
read -r s640 m640 < <(measure "$BIN" synth --out "$WORK/s640" --pairs "$PAIRS" --preset mix \
  --motion mix --seed 1 --threads "$THREADS" --quiet)
echo "synth 640x480:   $(rate "$PAIRS" "$s640") pairs/s  (${s640} s, peak RSS ${m640} MiB; target >= 2)"
read -r s256 m256 < <(measure "$BIN" synth --out "$WORK/s256" --pairs "$PAIRS" --preset mix \
  --motion mix --seed 1 --width 256 --height 192 --threads "$THREADS" --quiet)
echo "synth 256x192:   $(rate "$PAIRS" "$s256") pairs/s  (${s256} s, peak RSS ${m256} MiB; target >= 10)"
read -r se me < <(measure "$BIN" eval --pairs "$WORK/s640/pairs_with_gt.txt" --quiet)
echo "eval (baseline): $(rate "$PAIRS" "$se") pairs/s  (${se} s, peak RSS ${me} MiB; 1 thread, no cache)"
read -r sp mp < <(measure "$BIN" prepare --pairs "$WORK/s640/pairs_with_gt.txt" \
  --out "$WORK/cache.h5" --threads "$THREADS" --quiet)
echo "prepare 640x480: $(rate "$PAIRS" "$sp") pairs/s  (${sp} s, peak RSS ${mp} MiB;" \
  "$(awk -v a="$se" -v b="$sp" 'BEGIN { printf "%.2f", a / b }')x eval's rate;" \
  "cache $(du -k "$WORK/cache.h5" | awk -v n="$PAIRS" '{printf "%.0f", $1 / n}') KiB a pair)"
