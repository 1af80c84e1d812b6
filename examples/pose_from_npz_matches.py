#!/usr/bin/env python3
"""The relative pose, with its uncertainty, from SuperGlue / LightGlue matches saved in an .npz.

SuperGlue's match_pairs.py writes keypoints0 (N0 x 2), keypoints1 (N1 x 2), matches (N0, the
index in keypoints1 or -1) and match_confidence (N0); a LightGlue script that saves the same
keys (or points0 / points1 of the matched pairs) works too.

  PYTHONPATH=build/python python3 examples/pose_from_npz_matches.py m.npz fx,fy,cx,cy [K1]
"""
import argparse
import json

import numpy as np

import uafusion


def matched_points(path):
    d = np.load(path)
    if "points0" in d:
        return d["points0"], d["points1"], d.get("scores")
    valid = d["matches"] > -1
    x0 = d["keypoints0"][valid]
    x1 = d["keypoints1"][d["matches"][valid]]
    scores = d["match_confidence"][valid] if "match_confidence" in d else None
    return x0, x1, scores


def camera(text):
    fx, fy, cx, cy = map(float, text.split(","))
    return {"fx": fx, "fy": fy, "cx": cx, "cy": cy}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("npz")
    ap.add_argument("K0", type=camera, help="fx,fy,cx,cy of image 0 (pixels)")
    ap.add_argument("K1", type=camera, nargs="?", help="of image 1 (default: K0)")
    a = ap.parse_args()
    x0, x1, scores = matched_points(a.npz)
    r = uafusion.estimate_relative_pose_result(x0, x1, a.K0, a.K1 or a.K0, scores=scores)
    if r["status"] != "success":
        raise SystemExit("no pose: " + r["message"])
    sigma_deg = np.degrees(1 / np.sqrt(r["lambda"]))
    print(json.dumps({
        "cam1_from_cam0": {k: v.tolist() for k, v in r["cam1_from_cam0"].items()},
        "sigma_deg": dict(zip(uafusion.param_names, sigma_deg.round(4).tolist())),
        "inliers": int(r["num_inliers"]), "matches": int(r["num_matches"]),
        "configuration": r["configuration"]}, indent=1))


if __name__ == "__main__":
    main()
