#!/usr/bin/env python3
"""Chooses the a-contrario test's threshold (`--max-log10-nfa`) from labelled pairs.

The test's textbook threshold, log10 NFA < 0, assumes that wrong matches are uniform over the
image. Real wrong matches are not (repeated texture, one surface seen twice), so a consensus that
uniform chance would not give can still be chance. This script reads `uafusion eval` records of
geometric poses made with the test off or at a looser threshold than any it tries (every record
carries `log10_nfa`), sorts the poses into right (max(err_R, err_t) below --right), wrong (err_R
above --wrong) and between, and prints for each threshold how many of each it would fail. It
picks the threshold that maximizes wrong poses failed minus right poses failed (one silent wrong
pose costs as much as one lost right pose) and prints it last. Fit it on training data (the
posed sequences), never on the sets it will be judged on.

    scripts/nfa_threshold.py RECORDS.jsonl [...] [--right 10] [--wrong 20]
"""
import argparse
import json
import sys

THRESHOLDS = [0.0, -0.5, -1.0, -1.5, -2.0, -2.5, -3.0, -3.5, -4.0, -4.5, -5.0, -6.0, -8.0, -10.0]


def read_poses(paths):
    """(max error, rotation error, log10 NFA) of every geometric pose with a finite NFA."""
    poses = []
    for path in paths:
        with open(path) as f:
            for line in f:
                r = json.loads(line)
                if r.get("method", "geometric") != "geometric" or r.get("status") != "success":
                    continue
                if r.get("log10_nfa") is None:
                    continue
                poses.append((max(r["err_R"], r["err_t"]), r["err_R"], r["log10_nfa"]))
    return poses


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("records", nargs="+")
    ap.add_argument("--right", type=float, default=10.0, help="right: max(err_R, err_t) below, deg")
    ap.add_argument("--wrong", type=float, default=20.0, help="wrong: err_R above, deg")
    a = ap.parse_args()
    poses = read_poses(a.records)
    right = [p for p in poses if p[0] < a.right]
    wrong = [p for p in poses if p[1] > a.wrong]
    between = len(poses) - len(right) - len(wrong)
    if not right or not wrong:
        sys.exit("nfa_threshold.py: need both right and wrong poses among the records")
    print(f"{len(poses)} poses: {len(right)} right (max error < {a.right:g} deg), {len(wrong)} "
          f"wrong (R error > {a.wrong:g} deg), {between} between")
    print("| log10 NFA below | right failed | between failed | wrong failed | wrong among kept |")
    print("|---|---|---|---|---|")
    best = None
    for t in THRESHOLDS:
        lost = sum(p[2] >= t for p in right)
        caught = sum(p[2] >= t for p in wrong)
        kept = sum(p[2] < t for p in poses)
        mid = sum(p[2] >= t for p in poses) - lost - caught
        share = 100.0 * (len(wrong) - caught) / kept if kept else 0.0
        print(f"| {t:g} | {lost} ({100.0 * lost / len(right):.1f}%) | {mid} | {caught} of "
              f"{len(wrong)} | {share:.1f}% |")
        if best is None or caught - lost > best[1]:
            best = (t, caught - lost)
    print(f"chosen: --max-log10-nfa {best[0]:g} (wrong failed - right failed = {best[1]})")


if __name__ == "__main__":
    main()
