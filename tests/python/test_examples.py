"""The examples in examples/ run as documented and agree with the CLI."""
import json
import os
import subprocess
import sys

import numpy as np

import uafusion
from conftest import REPO, run_cli_json

K_FLAG = "554.2562584,554.2562584,319.5,239.5"


def run_example(name, *args):
    return subprocess.run([sys.executable, os.path.join(REPO, "examples", name), *args],
                          check=True, capture_output=True, text=True).stdout


def test_pose_from_superglue_npz(cli, demo_images, tmp_path):
    img = [uafusion.read_image(p) for p in demo_images]
    m = uafusion.match(img[0], img[1])
    n = len(m["points0"])
    # SuperGlue's layout: every keypoint, with the index of its match in image 1 or -1.
    np.savez(tmp_path / "m.npz", keypoints0=np.vstack([m["points0"], np.zeros((3, 2))]),
             keypoints1=m["points1"], matches=np.r_[np.arange(n), -np.ones(3, int)],
             match_confidence=np.r_[m["scores"], np.zeros(3)])
    out = json.loads(run_example("pose_from_npz_matches.py", str(tmp_path / "m.npz"), K_FLAG))
    assert out["matches"] == n
    np.savetxt(tmp_path / "m.txt", np.hstack([m["points0"], m["points1"]]), fmt="%.17g")
    want = run_cli_json(cli, "geometric", *demo_images, "--K0", K_FLAG, "--matches",
                        str(tmp_path / "m.txt"))
    np.testing.assert_allclose(out["cam1_from_cam0"]["R"], want["R"], atol=1e-9)
    assert out["inliers"] == want["inliers"]


def test_eval_pairs_file_matches_uafusion_eval(cli, tmp_path):
    pairs = os.path.join(REPO, "data", "demo", "pairs_with_gt.txt")
    out = run_example("eval_pairs_file.py", pairs).splitlines()[-1]
    summary = tmp_path / "s.json"
    subprocess.run([cli, "eval", "--pairs", pairs, "--method", "geometric", "--summary",
                    str(summary)], check=True, capture_output=True)
    s = json.load(open(summary))
    assert "R mean %.3f" % s["rot_err_mean"] in out, (out, s)
    assert "AUC@5/10/20 %.1f/" % s["auc5"] in out, (out, s)
