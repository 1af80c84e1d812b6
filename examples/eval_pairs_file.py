#!/usr/bin/env python3
"""Evaluate the geometric pose on a SuperGlue pairs file from Python: mean and median errors and
pose AUC@5/10/20, as `uafusion eval --method geometric` reports them.

  PYTHONPATH=build/python python3 examples/eval_pairs_file.py data/demo/pairs_with_gt.txt
"""
import sys

import numpy as np

import uafusion


def main(path):
    errors = []
    for p in uafusion.read_pairs_file(path):
        if p["cam1_from_cam0"] is None or p["K0"] is None:
            raise SystemExit("%s:%d: needs intrinsics and ground truth" % (path, p["line"]))
        if p["rot0"] or p["rot1"]:
            raise SystemExit("%s:%d: rotated pairs: use `uafusion eval`" % (path, p["line"]))
        img0, img1 = uafusion.read_image(p["image0"]), uafusion.read_image(p["image1"])
        T = p["cam1_from_cam0"]
        try:
            r = uafusion.pose(img0, img1, p["K0"], p["K1"], geometric_only=True)
            e = uafusion.pose_errors(np.array(r["R"]), np.array(r["t"]), T[:3, :3], T[:3, 3])
        except ValueError as failure:  # no pose: counted as 180 degrees, as eval does
            print("%s:%d: %s" % (path, p["line"], failure), file=sys.stderr)
            e = (180.0, 180.0)
        errors.append(e)
        print("%s %s err_R %.3f err_t %.3f" % (p["image0"], p["image1"], *e))
    e = np.array(errors)
    auc = uafusion.pose_auc(e.max(axis=1).tolist())
    print("pairs %d  R mean %.3f median %.3f  t mean %.3f median %.3f  AUC@5/10/20 %.1f/%.1f/%.1f"
          % (len(e), e[:, 0].mean(), np.median(e[:, 0]), e[:, 1].mean(),
             np.median(e[:, 1]), *auc))


if __name__ == "__main__":
    main(sys.argv[1])
