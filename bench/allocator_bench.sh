#!/bin/bash
# eval's time per pair with freed memory kept in the heap (the CLI's default,
# util/allocator_tuning.h) against glibc's defaults (UAFUSION_DEFAULT_MALLOC=1), alternating in
# one run so that the machine's noise hits both alike. Same poses either way (checked).
#
#   bench/allocator_bench.sh [BUILD_DIR=build] [PAIRS_FILE] [ROUNDS=3]
#
# Without PAIRS_FILE it renders 30 pairs at 640x480 (synth --seed 11) into a temporary folder.
# Then SIFT alone on the bundled pair, call after call, under glibc's defaults, the CLI's setting
# and huge pages (sift_memory_bench).
set -euo pipefail
build=${1:-build}
pairs=${2:-}
rounds=${3:-3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
if [ -z "$pairs" ]; then
  "$build/uafusion" synth --out "$tmp/set" --pairs 30 --width 640 --height 480 --seed 11 --quiet
  pairs=$tmp/set/pairs_with_gt.txt
fi
run() {  # $1: label, $2: env; prints the wall time of one eval in seconds
  local t0 t1
  t0=$(date +%s.%N)
  env $2 "$build/uafusion" eval --pairs "$pairs" --method geometric --quiet \
    --out "$tmp/$1.jsonl" > /dev/null
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" 'BEGIN {printf "%.3f", b - a}'
}
kept=() default=()
for ((r = 0; r < rounds; ++r)); do
  kept+=("$(run kept UAFUSION_DEFAULT_MALLOC=0)")
  default+=("$(run default UAFUSION_DEFAULT_MALLOC=1)")
done
# The poses must not depend on the allocator (lo-ransac's own "ms" is a timing too).
strip() { sed -E 's/"(time_ms|timings_ms|ms)":(\{[^}]*\}|[0-9.e+-]+),?//g' "$1"; }
if ! cmp -s <(strip "$tmp/kept.jsonl") <(strip "$tmp/default.jsonl"); then
  echo "allocator_bench: the records differ beyond their timings" >&2
  exit 1
fi
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR] = $1} END {print a[int((NR + 1) / 2)]}'; }
n=$(grep -vc '^#' "$pairs")
mk=$(median "${kept[@]}") md=$(median "${default[@]}")
echo "eval --method geometric on $n pairs, median of $rounds rounds each:"
awk -v k="$mk" -v d="$md" 'BEGIN {printf "  memory kept (default) %.2f s, glibc defaults %.2f s: %.2fx faster\n", k, d, d / k}'
demo=$(dirname "$0")/../data/demo/images
echo "SIFT matching of the bundled 640x480 pair, call after call in one process:"
for setting in "" "--keep-freed-memory"; do
  "$build/bench/sift_memory_bench" "$demo/pair00000_0.png" "$demo/pair00000_1.png" $setting |
    sed 's/^/  /'
done
GLIBC_TUNABLES=glibc.malloc.hugetlb=1 "$build/bench/sift_memory_bench" \
  "$demo/pair00000_0.png" "$demo/pair00000_1.png" | sed 's/^/  huge pages, /'
# The first call of a process (what `uafusion pose` pays) with the memory kept, without and with
# the heap prefaulted (util/allocator_tuning.h: PrefaultHeap), alternating in one run; the
# prefault's own time is in its first call. Medians of 2 * rounds + 1 processes each.
first() {  # the first call's milliseconds
  "$build/bench/sift_memory_bench" "$demo/pair00000_0.png" "$demo/pair00000_1.png" --calls 1 \
    --keep-freed-memory "$@" | sed -E 's/.*: ([0-9.]+) ms.*/\1/'
}
plain=() pre=()
for ((r = 0; r < 2 * rounds + 1; ++r)); do
  plain+=("$(first)")
  pre+=("$(first --prefault)")
done
mp=$(median "${plain[@]}") mq=$(median "${pre[@]}")
echo "SIFT matching of the bundled pair, first call of a process (medians of $((2 * rounds + 1))):"
awk -v p="$mp" -v q="$mq" -v all="${pre[*]}" 'BEGIN {printf "  memory kept %.1f ms, and heap prefaulted %.1f ms (each: %s): %.2fx faster\n", p, q, all, p / q}'
