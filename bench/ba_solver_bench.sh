#!/bin/bash
# The geometric stage with the project's BA solver (refine/two_view_lm.h, the default) against
# Ceres' (--ba-solver ceres) on real pairs: `eval --method geometric,opencv` with each, one after
# the other in one run, then scripts/compare_runs.py per set (pairs whose status changed or whose
# errors moved by more than 0.01 degree, the mean errors, the median ms of the refinement and of
# the whole stage). The OpenCV rows do not use the BA: they show the machine's noise.
#
#   bench/ba_solver_bench.sh [BUILD_DIR=build] [SET_FOLDER...]
#
# A set folder holds pairs_with_gt.txt. Without one: every set of ../shared/data that has one.
set -euo pipefail
build=${1:-build}
shift || true
sets=("$@")
if [ ${#sets[@]} -eq 0 ]; then
  for f in ../shared/data/*/pairs_with_gt.txt ../shared/data/sequences/*/pairs_with_gt.txt; do
    [ -f "$f" ] && sets+=("$(dirname "$f")")
  done
fi
if [ ${#sets[@]} -eq 0 ]; then
  echo "ba_solver_bench: no set folder given and none in ../shared/data" >&2
  exit 2
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for set in "${sets[@]}"; do
  name=$(basename "$set")
  for solver in ceres schur_lm; do
    "$build/uafusion" eval --pairs "$set/pairs_with_gt.txt" --method geometric,opencv \
      --ba-solver "$solver" --out "$tmp/$name.$solver.jsonl" > "$tmp/$name.$solver.txt" 2>&1
  done
  echo "== $name (ceres -> schur_lm)"
  /usr/bin/python3 "$(dirname "$0")/../scripts/compare_runs.py" "$tmp/$name.ceres.jsonl" \
    "$tmp/$name.schur_lm.jsonl"
done
