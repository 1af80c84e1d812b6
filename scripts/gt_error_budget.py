#!/usr/bin/env python3
"""How much ground-truth error would explain an over-confident sigma on a real set.

  scripts/gt_error_budget.py EVAL.jsonl [EVAL2.jsonl ...]

EVAL.jsonl is `uafusion eval --method geometric,dnn,fused` output (its fused records carry
theta_g, lambda_g and theta_gt). The model: the error of pose
parameter k on a pair is the estimator's (its sigma_k, from lambda_g) plus an error of the ground
truth that is independent of it and has one spread sigma_gt_k over the whole set. sigma_gt_k is
the smallest value >= 0 for which the median of e_k^2 / (sigma_k^2 + sigma_gt_k^2) is a
Gaussian's (0.455, the median of chi^2 with 1 dof), found by bisection. A set whose sigma is
honest gets sigma_gt = 0; a set whose labels are exact but whose sigma is too small would also
get a positive sigma_gt, so the number is an upper bound on the ground truth's share, and it is
read against what the set's own documentation says of its poses. Printed per parameter: sigma_gt
in degrees, the median estimator sigma, and the share within 1 sigma before and after adding it.
Standard library only (runs on Debian's /usr/bin/python3)."""
import json
import math
import statistics
import sys

NAMES = ("alpha", "beta", "yaw", "pitch", "roll")
MEDIAN_CHI2_1 = 0.45493642311957283


def wrap(d):
    return (d + math.pi) % (2 * math.pi) - math.pi


def errors_and_sigmas(records, k):
    out = []
    for r in records:
        lam = r["lambda_g"][k]
        if not lam or lam <= 0:
            continue
        d = r["theta_g"][k] - r["theta_gt"][k]
        out.append((abs(d if k == 0 else wrap(d)), 1.0 / math.sqrt(lam)))
    return out


def median_z2(pairs, sigma_gt):
    return statistics.median(e * e / (s * s + sigma_gt * sigma_gt) for e, s in pairs)


def fit_sigma_gt(pairs):
    if median_z2(pairs, 0.0) <= MEDIAN_CHI2_1:
        return 0.0
    lo, hi = 0.0, max(e for e, _ in pairs) + 1e-12
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if median_z2(pairs, mid) > MEDIAN_CHI2_1 else (lo, mid)
    return hi


def within_1(pairs, sigma_gt):
    return 100.0 * sum(e * e <= s * s + sigma_gt * sigma_gt for e, s in pairs) / len(pairs)


def main(paths):
    deg = 180.0 / math.pi
    for path in paths:
        with open(path) as f:
            records = [json.loads(line) for line in f]
        records = [r for r in records if r.get("method") == "fused"
                   and r.get("geometric_status") == "success"]
        print("\n{}: {} pairs with a geometric pose".format(path, len(records)))
        if len(records) < 5:
            print("  too few pairs to fit")
            continue
        print("| parameter | sigma_gt (deg) | median sigma_g (deg) | within 1 sigma: sigma_g -> with sigma_gt |")
        print("|---|---|---|---|")
        for k, name in enumerate(NAMES):
            pairs = errors_and_sigmas(records, k)
            g = fit_sigma_gt(pairs)
            print("| {} | {:.3f} | {:.3f} | {:.0f}% -> {:.0f}% |".format(
                name, g * deg, statistics.median(s for _, s in pairs) * deg, within_1(pairs, 0.0),
                within_1(pairs, g)))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
