#!/usr/bin/env bash
# speed_ab.sh BEFORE AFTER [ROUNDS]: two speed_bench binaries (e.g. one built at an older commit)
# run alternately, ROUNDS times each (default 8), and the median over rounds of each one's
# "pipeline ... = Rx OpenCV" ratio per n. Each ratio is already against OpenCV in the same run;
# alternating the binaries and taking medians keeps a noisy machine's slow rounds out of the
# comparison of the two.
#   git worktree add /tmp/old OLD_COMMIT && cmake -S /tmp/old -B /tmp/old/build \
#     -DCMAKE_BUILD_TYPE=Release && cmake --build /tmp/old/build --target speed_bench
#   bench/speed_ab.sh /tmp/old/build/bench/speed_bench build/bench/speed_bench
set -euo pipefail
before=$1 after=$2 rounds=${3:-8}
filter='BM_Pipeline/|BM_OpenCvFindEssentialRecoverPose/'
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for ((i = 1; i <= rounds; i++)); do
  for which in before after; do
    bin=$before; [[ $which == after ]] && bin=$after
    "$bin" --benchmark_filter="$filter" 2>/dev/null |
      sed -n "s/^n= *\([0-9]*\) .*| pipeline \([0-9.]*\) ms = \([0-9.]*\)x OpenCV.*/$which \1 \2 \3/p" >> "$out"
  done
done
/usr/bin/python3 - "$out" "$rounds" <<'PY'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
print(f"median of {sys.argv[2]} alternating rounds: pipeline ms, ratio to OpenCV in the same run")
for n in sorted({int(r[1]) for r in rows}):
    line = f"n={n:5d}"
    for which in ("before", "after"):
        ms = [float(r[2]) for r in rows if r[0] == which and int(r[1]) == n]
        ratio = [float(r[3]) for r in rows if r[0] == which and int(r[1]) == n]
        line += f"  {which} {statistics.median(ms):6.1f} ms = {statistics.median(ratio):.2f}x" \
                f" (range {min(ratio):.2f}-{max(ratio):.2f})"
    print(line)
PY
