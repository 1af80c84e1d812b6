#!/usr/bin/python3
"""Is a pair's geometric pose the lowest MSAC minimum near it? For one pair of a sequence's anchor
matches (SET/anchors/matches/NNN.txt), solves it with `uafusion geometric --matches --json`, then
refines, on the Sampson error in pixels (Cauchy IRLS on the matches within each round's
threshold), both from the ground truth and from our pose, with threshold schedules that start
at 1x to 8x of 1 px. Prints the MSAC cost at 1 px (sum of min(d^2, 1)), the inliers within 1 px
and the rotation error of each end point. Used to tell a search failure (a lower minimum near
the truth that the local optimization does not reach) from a score that prefers a wrong pose.

scripts/anchor_basin_probe.py SET PAIR [BINARY] [extra flags for uafusion geometric ...]"""
import json, os, subprocess, sys
import numpy as np

def skew(t):
    return np.array([[0, -t[2], t[1]], [t[2], 0, -t[0]], [-t[1], t[0], 0]])

def expm(w):
    th = np.linalg.norm(w)
    if th < 1e-12:
        return np.eye(3) + skew(w)
    k = skew(w / th)
    return np.eye(3) + np.sin(th) * k + (1 - np.cos(th)) * k @ k

def sampson_px(R, t, x0, x1, f):
    E = skew(t / np.linalg.norm(t)) @ R
    Ex0, Etx1 = x0 @ E.T, x1 @ E
    num = np.sum(x1 * Ex0, 1)
    den = Ex0[:, 0] ** 2 + Ex0[:, 1] ** 2 + Etx1[:, 0] ** 2 + Etx1[:, 1] ** 2
    return np.abs(num) / np.sqrt(den) * f

def refine(R, t, x0, x1, f, schedule):
    """Cauchy IRLS (scale: the round's threshold) over rotation and unit translation, on the
    matches within each round's threshold, re-selected three times a round."""
    def pose(p, R0):
        a, b = p[3], p[4]
        return expm(p[:3]) @ R0, np.array([np.cos(a) * np.sin(b), np.sin(a) * np.sin(b), np.cos(b)])
    for th in schedule:
        for _ in range(3):
            sel = sampson_px(R, t, x0, x1, f) < th
            tt = t / np.linalg.norm(t)
            p = np.r_[0.0, 0.0, 0.0, np.arctan2(tt[1], tt[0]), np.arccos(np.clip(tt[2], -1, 1))]
            R0 = R
            fun = lambda q: sampson_px(*pose(q, R0), x0[sel], x1[sel], f) / th
            for _ in range(30):
                r = fun(p)
                w = 1.0 / np.sqrt(1.0 + r ** 2)
                J = np.stack([(fun(p + 1e-7 * e) - r) / 1e-7 for e in np.eye(5)], 1)
                dp = np.linalg.lstsq((J * w[:, None]).T @ (J * w[:, None]) + 1e-9 * np.eye(5),
                                     -(J * w[:, None]).T @ (r * w), rcond=None)[0]
                p = p + dp
                if np.linalg.norm(dp) < 1e-10:
                    break
            R, t = pose(p, R0)
    return R, t

def rot_err(R, Rg):
    return np.degrees(np.arccos(np.clip((np.trace(R @ Rg.T) - 1) / 2, -1, 1)))

def main():
    root, pair = sys.argv[1], int(sys.argv[2])
    binary = sys.argv[3] if len(sys.argv) > 3 else "build/uafusion"
    lines = [l.split() for l in open(os.path.join(root, "pairs_with_gt.txt"))
             if l.strip() and not l.startswith("#")]
    f = lines[pair]
    K0, K1 = np.array(f[4:13], float).reshape(3, 3), np.array(f[13:22], float).reshape(3, 3)
    T = np.array(f[22:38], float).reshape(4, 4)
    path = os.path.join(root, "anchors", "matches", f"{pair:03d}.txt")
    k = lambda K: f"{K[0, 0]},{K[1, 1]},{K[0, 2]},{K[1, 2]}"
    out = subprocess.run([binary, "geometric", os.path.join(root, f[0]), os.path.join(root, f[1]),
                          "--K0", k(K0), "--K1", k(K1), "--matches", path, "--json"] + sys.argv[4:],
                         capture_output=True, text=True)
    r = json.loads(out.stdout)
    m = np.loadtxt(path)
    x0 = np.c_[m[:, :2], np.ones(len(m))] @ np.linalg.inv(K0).T
    x1 = np.c_[m[:, 2:], np.ones(len(m))] @ np.linalg.inv(K1).T
    fpx = 0.5 * (K0[0, 0] + K1[0, 0])
    Rg, tg = T[:3, :3], T[:3, 3]
    def report(name, R, t):
        e = sampson_px(R, t, x0, x1, fpx)
        print(f"{name:34s} MSAC(1 px) {np.minimum(e ** 2, 1).sum():7.2f}  inliers {int((e < 1).sum()):3d}"
              f"  R error {rot_err(R, Rg):6.2f} deg")
    print(f"{os.path.basename(root.rstrip('/'))} pair {pair}: {len(m)} matches, status {r['status']}")
    R, t = np.array(r["R"]), np.array(r["t"])
    report("ground truth", Rg, tg)
    report("ours", R, t)
    for start, (R0, t0) in (("truth", (Rg, tg)), ("ours", (R, t))):
        for schedule in ([1], [2, 1.5, 1], [4, 3, 2, 1], [8, 4, 2, 1]):
            Rr, tr = refine(R0, t0, x0, x1, fpx, schedule)
            report(f"from {start}, thresholds {schedule}", Rr, tr)

if __name__ == "__main__":
    main()
