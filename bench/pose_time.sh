#!/usr/bin/env bash
# pose_time.sh [ROUNDS] [BIN ...]: `uafusion pose` on the bundled pair (the quick start's), one
# fresh process a run, ROUNDS rounds (default 10). Each round runs every BIN (default
# build/uafusion) once as it is, then the first BIN with UAFUSION_NO_PREFAULT=1, the baseline of
# the same run (the first pair's page faults taken one at a time). Prints, per configuration, the
# median and range of the split that `pose` prints (match, geometric, network, their total) and of
# the process's wall time, and the total's median as a ratio to the baseline's. Alternating keeps
# a noisy machine's slow spells out of the comparison. Issue 13's target: a total under 120 ms.
#   bench/pose_time.sh 12 /tmp/old/build/uafusion build/uafusion
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-10}
shift || true
bins=("$@")
[[ ${#bins[@]} -gt 0 ]] || bins=(build/uafusion)
pair=(data/demo/images/pair00000_0.png data/demo/images/pair00000_1.png
  --K0 554.2562584,554.2562584,319.5,239.5)
out=$(mktemp)
trap 'rm -f "$out"' EXIT
run() {  # LABEL BIN [ENV...]
  local label=$1 bin=$2 start end line
  shift 2
  start=$(date +%s%N)
  line=$(env "$@" "$bin" pose "${pair[@]}" | sed -n 's/.*time ms: \(.*\)/\1/p')
  end=$(date +%s%N)
  [[ -n $line ]] || { echo "pose_time.sh: $bin printed no timings" >&2; exit 1; }
  echo "$label $line wall $(((end - start) / 1000000))" >> "$out"
}
for ((i = 1; i <= rounds; i++)); do
  for k in "${!bins[@]}"; do run "$k:${bins[$k]}" "${bins[$k]}"; done
  run "baseline:${bins[0]}+UAFUSION_NO_PREFAULT=1" "${bins[0]}" UAFUSION_NO_PREFAULT=1
done
/usr/bin/python3 - "$out" "$rounds" <<'PY'
import collections, statistics, sys
runs = collections.OrderedDict()
for line in open(sys.argv[1]):
    label, *rest = line.split()
    runs.setdefault(label, []).append({k: float(v) for k, v in zip(rest[::2], rest[1::2])})
keys = ["match", "geometric", "network", "total", "wall"]
base = statistics.median(r["total"] for r in next(v for k, v in runs.items()
                                                  if k.startswith("baseline:")))
print(f"uafusion pose on the bundled pair, {sys.argv[2]} alternating rounds: median (range) ms")
for label, rs in runs.items():
    cells = []
    for k in keys:
        xs = [r[k] for r in rs if k in r]
        if xs:
            cells.append(f"{k} {statistics.median(xs):.1f} ({min(xs):.0f}-{max(xs):.0f})")
    total = statistics.median(r["total"] for r in rs)
    print(f"{label.split(':', 1)[1]}: " + "  ".join(cells) + f"  total/baseline {total / base:.2f}x")
PY
