#!/usr/bin/env python3
"""Two `uafusion eval` JSONL runs of the same pairs side by side, method by method: pairs whose
status changed, how far the errors moved (the largest change, and how many pairs moved by more
than 0.01 degree), the mean errors of each run, and the median time of the geometric stage's
refinement (RANSAC excluded) and of the whole stage. For a change that should move no pose (a
faster solver, a cap that changes no decision): every line should read 0 moved.
Standard library only (runs on Debian's /usr/bin/python3).

  scripts/compare_runs.py BEFORE.jsonl AFTER.jsonl"""
import json
import statistics
import sys


def load(path):
    out = {}
    with open(path) as f:
        for line in f:
            r = json.loads(line)
            if "method" in r and "line" in r:
                out[(r["line"], r["method"])] = r
    return out


def refine_ms(r):
    t = r.get("timings_ms", {})
    return t.get("refine", 0.0) + t.get("uncertainty", 0.0)


def stage_ms(r):
    t = r.get("timings_ms", {})
    return t.get("ransac", 0.0) + refine_ms(r)


def compare(a, b, method):
    keys = sorted(k for k in a if k[1] == method and k in b)
    if not keys:
        return
    status = sum(a[k].get("status") != b[k].get("status") for k in keys)
    moved, largest = 0, 0.0
    for k in keys:
        d = max(abs(a[k].get(e, 180.0) - b[k].get(e, 180.0)) for e in ("err_R", "err_t"))
        largest = max(largest, d)
        moved += d > 0.01
    mean = lambda run, e: statistics.fmean(run[k].get(e, 180.0) for k in keys)
    print(f"{method}: {len(keys)} pairs, {status} changed status, {moved} moved by > 0.01 deg "
          f"(largest {largest:.4f}); mean R {mean(a, 'err_R'):.3f} -> {mean(b, 'err_R'):.3f}, "
          f"mean t {mean(a, 'err_t'):.3f} -> {mean(b, 'err_t'):.3f}")
    timed = [k for k in keys
             if "refine" in a[k].get("timings_ms", {}) and "refine" in b[k].get("timings_ms", {})]
    if timed:
        med = lambda run, f: statistics.median(f(run[k]) for k in timed)
        print(f"  median ms: refinement + uncertainty {med(a, refine_ms):.2f} -> "
              f"{med(b, refine_ms):.2f}; RANSAC to uncertainty {med(a, stage_ms):.2f} -> "
              f"{med(b, stage_ms):.2f}")


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    a, b = load(sys.argv[1]), load(sys.argv[2])
    for method in sorted({k[1] for k in a}):
        compare(a, b, method)


if __name__ == "__main__":
    main()
