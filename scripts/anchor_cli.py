#!/usr/bin/python3
"""`uafusion geometric --matches` on a sequence's anchor matches (SET/anchors/matches/NNN.txt, in
original-image pixels), pair by pair through the CLI, as the anchors' README says to compare:
the path a user takes, with the CLI's --max-side resize (anchor_bench calls the solver on the
original cameras instead). Prints failures, R and t mean / median and AUC@5/10/20 of max(err_R,
err_t) in degrees (SuperGlue's pose AUC).

scripts/anchor_cli.py SET [BINARY] [extra flags for uafusion geometric ...]"""
import json, math, os, subprocess, sys

def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]

def errors(R, t, T):
    Rg = [T[0:3], T[4:7], T[8:11]]
    tg = [T[3], T[7], T[11]]
    M = matmul(R, [list(r) for r in zip(*Rg)])
    c = max(-1.0, min(1.0, (M[0][0] + M[1][1] + M[2][2] - 1) / 2))
    er = math.degrees(math.acos(c))
    n = math.sqrt(sum(x * x for x in t)) * math.sqrt(sum(x * x for x in tg))
    e = math.degrees(math.acos(max(-1.0, min(1.0, sum(a * b for a, b in zip(t, tg)) / n))))
    return er, min(e, 180 - e)

def auc(errs, th):
    errs = sorted(errs)
    rec = [(i + 1) / len(errs) for i in range(len(errs))]
    e, r = [0.0] + errs, [0.0] + rec
    k = sum(1 for x in e if x < th)
    xs, ys = e[:k] + [th], r[:k] + [r[k - 1]]
    return 100 * sum((xs[i + 1] - xs[i]) * (ys[i + 1] + ys[i]) / 2 for i in range(len(xs) - 1)) / th

def main():
    root = sys.argv[1]
    binary = sys.argv[2] if len(sys.argv) > 2 else "build/uafusion"
    extra = sys.argv[3:]
    lines = [l.split() for l in open(os.path.join(root, "pairs_with_gt.txt"))
             if l.strip() and not l.startswith("#")]
    R_err, t_err, fails = [], [], 0
    for i, f in enumerate(lines):
        K0, K1, T = [float(x) for x in f[4:13]], [float(x) for x in f[13:22]], [float(x) for x in f[22:38]]
        k = lambda K: f"{K[0]},{K[4]},{K[2]},{K[5]}"
        cmd = [binary, "geometric", os.path.join(root, f[0]), os.path.join(root, f[1]), "--K0", k(K0),
               "--K1", k(K1), "--matches", os.path.join(root, "anchors", "matches", f"{i:03d}.txt"),
               "--json"] + extra
        out = subprocess.run(cmd, capture_output=True, text=True)
        try:
            r = json.loads(out.stdout)
        except ValueError:
            r = {}
        if r.get("status") != "success":
            fails += 1
            R_err.append(180.0); t_err.append(180.0)
            continue
        er, et = errors(r["R"], r["t"], T)
        R_err.append(er); t_err.append(et)
    med = lambda v: sorted(v)[len(v) // 2] if len(v) % 2 else sum(sorted(v)[len(v) // 2 - 1:len(v) // 2 + 1]) / 2
    mx = [max(a, b) for a, b in zip(R_err, t_err)]
    print(f"{os.path.basename(root.rstrip('/'))}: {len(lines)} pairs, {fails} fail, R mean / median "
          f"{sum(R_err) / len(R_err):.2f} / {med(R_err):.2f}, t {sum(t_err) / len(t_err):.2f} / {med(t_err):.2f}, "
          f"AUC@5/10/20 {auc(mx, 5):.1f} / {auc(mx, 10):.1f} / {auc(mx, 20):.1f}")

main()
