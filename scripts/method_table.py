#!/usr/bin/env python3
"""Per-method errors of an `uafusion eval --method geometric,dnn,fused` JSONL, over all pairs and
over the pairs where geometry succeeded (and there, how many pairs the fusion made worse or better
than geometry by more than 1 degree), with the share of each parameter's error within 1 and 2
sigma (also over the pairs where geometry failed, where the fused estimate is the network's).
Standard library only (runs on Debian's /usr/bin/python3).

  scripts/method_table.py EVAL.jsonl [EVAL2.jsonl ...] [--within 1,2,3]

--within: the levels of sigma of the coverage table (default 1,2).

The errors are the ones eval wrote (err_R_g/d/f, err_t_g/d/f, degrees, 180 where a method
failed); AUC@5/10/20 is SuperGlue's pose AUC of max(err_R, err_t), as eval's summary."""
import json
import math
import statistics
import sys

NAMES = ("alpha", "beta", "yaw", "pitch", "roll")


def pose_auc(errors, thresholds=(5, 10, 20)):
    """SuperGlue's pose_auc (as eval/pose_metrics.cc): trapezoids of the recall curve up to t."""
    errs, n, out = sorted(errors), len(errors), []
    for t in thresholds:
        area, prev_e, prev_r = 0.0, 0.0, 0.0
        for k, e in enumerate(errs):
            if e >= t:
                break
            r = (k + 1) / n
            area += 0.5 * (prev_r + r) * (e - prev_e)
            prev_e, prev_r = e, r
        area += prev_r * (t - prev_e)
        out.append(100.0 * area / t)
    return out


def wrap(d):
    return (d + math.pi) % (2 * math.pi) - math.pi


def coverage(records, key, levels=(1.0, 2.0)):
    """Share within each level of sigma (1 and 2 by default) per parameter of theta_KEY under
    lambda_KEY, in percent."""
    within, n = [[0] * len(levels) for _ in range(5)], [0] * 5
    for r in records:
        th, lam, gt = r.get("theta_" + key), r.get("lambda_" + key), r["theta_gt"]
        if th is None or lam is None:
            continue
        for k in range(5):
            if not lam[k] or lam[k] <= 0:
                continue
            d = th[k] - gt[k] if k == 0 else wrap(th[k] - gt[k])
            z = abs(d) * math.sqrt(lam[k])
            n[k] += 1
            for i, level in enumerate(levels):
                within[k][i] += z <= level
    return [[100.0 * a / m if m else float("nan") for a in w] for w, m in zip(within, n)]


def row(name, records, suffix):
    R = [r["err_R_" + suffix] for r in records]
    t = [r["err_t_" + suffix] for r in records]
    auc = pose_auc([max(a, b) for a, b in zip(R, t)])
    return "| {} | {} | {:.2f} / {:.2f} | {:.2f} / {:.2f} | {:.1f} / {:.1f} / {:.1f} |".format(
        name, len(records), statistics.mean(R), statistics.median(R), statistics.mean(t),
        statistics.median(t), *auc)


def main(args):
    # --within 1,2,3: the levels of sigma of the coverage table (default 1,2).
    levels = (1.0, 2.0)
    if "--within" in args:
        i = args.index("--within")
        levels = tuple(float(v) for v in args[i + 1].split(","))
        args = args[:i] + args[i + 2:]
    paths = args
    for path in paths:
        with open(path) as f:
            records = [json.loads(line) for line in f if '"method":"fused"' in line]
        if not records:
            print(path + ": no fused records (run eval with --method geometric,dnn,fused)")
            continue
        ok = [r for r in records if r.get("geometric_status") == "success"]
        failed = [r for r in records if r.get("geometric_status") != "success"]
        print("\n" + path)
        print("| method | pairs | R mean / median | t mean / median | AUC@5 / 10 / 20 |")
        print("|---|---|---|---|---|")
        for subset, rs in (("all", records), ("geometry ok", ok)):
            if not rs:
                continue
            for name, suffix in (("geometric", "g"), ("dnn", "d"), ("fused", "f")):
                print(row("{} ({})".format(name, subset), rs, suffix))
        if ok:
            gap = [max(r["err_R_f"], r["err_t_f"]) - max(r["err_R_g"], r["err_t_g"]) for r in ok]
            print("fused against geometric where geometry ok: max(err_R, err_t) worse by > 1 deg on"
                  " {}, better by > 1 deg on {}, of {}".format(
                      sum(d > 1.0 for d in gap), sum(d < -1.0 for d in gap), len(ok)))
        print("| sigma | pairs | " + " | ".join(NAMES) + " |  (within " +
              " / ".join("{:g} sigma".format(v) for v in levels) + ", %)")
        print("|---|---|" + "---|" * 5)
        # Where geometry failed the fused estimate is the network's (lambda_g = 0).
        for subset, rs, keys in (("all", records, "df"), ("geometry ok", ok, "gdf"),
                                 ("geometry failed", failed, "df")):
            if not rs:
                continue
            for key in keys:
                cov = coverage(rs, key, levels)
                print("| {} ({}) | {} | {} |".format(
                    {"g": "geometric", "d": "dnn", "f": "fused"}[key], subset, len(rs),
                    " | ".join(" / ".join("{:.0f}".format(v) for v in c) for c in cov)))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
