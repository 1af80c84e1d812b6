#!/usr/bin/env python3
"""Compares two `uafusion eval` JSONLs of the same pairs on the pairs where the first took the
plane model (its geometric record has "model": "plane"): mean and median errors of geometry and
of the fusion, and on how many pairs max(R, t) is better or worse by more than 1 degree.

usage: plane_model_pairs.py WITH_PLANE_MODEL.jsonl WITHOUT.jsonl
"""
import json
import statistics
import sys


def load(path):
    with open(path) as f:
        return {(r["img0"], r["method"]): r for r in map(json.loads, f)}


def main(with_plane, without):
    a, b = load(with_plane), load(without)
    for method in ("geometric", "fused"):
        rows = [(a[k], b[k]) for k in a
                if k[1] == method and k in b and a.get((k[0], "geometric"), {}).get("model") == "plane"]
        if not rows:
            print(f"{method}: no pair with the plane model")
            continue

        def stat(f, key, side):
            return f(r[side][key] for r in rows)

        def worst(r):
            return max(r["err_R"], r["err_t"])

        print(f"{method}: {len(rows)} pairs with the plane model (the other run in brackets): "
              f"mean R {stat(statistics.mean, 'err_R', 0):.3f} ({stat(statistics.mean, 'err_R', 1):.3f}), "
              f"mean t {stat(statistics.mean, 'err_t', 0):.3f} ({stat(statistics.mean, 'err_t', 1):.3f}), "
              f"median R {stat(statistics.median, 'err_R', 0):.3f} ({stat(statistics.median, 'err_R', 1):.3f}), "
              f"median t {stat(statistics.median, 'err_t', 0):.3f} ({stat(statistics.median, 'err_t', 1):.3f}); "
              f"max(R, t) better by > 1 deg on {sum(worst(x) + 1 < worst(y) for x, y in rows)}, "
              f"worse on {sum(worst(x) > worst(y) + 1 for x, y in rows)}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
