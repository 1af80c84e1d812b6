#!/usr/bin/env bash
# ThreadSanitizer on the multi-threaded commands: synth (parallel rendering) and prepare (parallel
# solving and the cache writer), core build only, in its own build folder.
#   scripts/tsan.sh [BUILD_DIR]
# OpenCV's TBB pool and its uninstrumented kernels race in TSan's eyes with any worker count (one
# included); scripts/tsan.supp silences exactly those frames, so a report names our code.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build-tsan}
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DUAFUSION_WITH_TORCH=OFF \
  -DUAFUSION_BUILD_BENCH=OFF -DUAFUSION_BUILD_TESTS=OFF -DUAFUSION_PYTHON=OFF -DUAFUSION_SANITIZE=thread
cmake --build "$dir" -j"$(nproc)" --target uafusion
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export TSAN_OPTIONS="suppressions=$PWD/scripts/tsan.supp print_suppressions=1 halt_on_error=1 exitcode=66 second_deadlock_stack=1"
bin="$dir/uafusion"
"$bin" synth --out "$work/synth" --pairs 8 --seed 11 --threads 4 --width 320 --height 240 --quiet
"$bin" prepare --pairs "$work/synth/pairs_with_gt.txt" --out "$work/cache.h5" --threads 4 \
  --width 64 --height 48 --quiet
"$bin" prepare --pairs "$work/synth/pairs_with_gt.txt" --out "$work/sharded.h5" --threads 3 \
  --shard 0/2 --width 64 --height 48 --quiet
echo "tsan: synth and prepare ran with 4 threads and no ThreadSanitizer report"
