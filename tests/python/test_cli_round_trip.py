"""The Python module gives what the CLI prints, to 1e-9, on the bundled pair."""
import subprocess
import warnings

import numpy as np
import pytest

import uafusion
from conftest import K_DEMO, run_cli_json

K_FLAG = "554.2562584,554.2562584,319.5,239.5"
VOLATILE = {"timings_ms", "time_ms", "ms", "img0", "img1", "note"}  # ms: lo-ransac's own time


def assert_same(a, b, path=""):
    """Equal records: numbers to 1e-9 (relative), everything else exactly."""
    if isinstance(a, dict):
        assert set(a) - VOLATILE == set(b) - VOLATILE, path
        for k in set(a) - VOLATILE:
            assert_same(a[k], b[k], path + "." + k)
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, "%s[%d]" % (path, i))
    elif isinstance(a, float) or isinstance(b, float):
        assert a == pytest.approx(b, rel=1e-9, abs=1e-12), path
    else:
        assert a == b, path


def test_geometric_matches_the_cli(cli, demo_images):
    want = run_cli_json(cli, "geometric", *demo_images, "--K0", K_FLAG)
    img = [uafusion.read_image(p) for p in demo_images]
    got = uafusion.pose(img[0], img[1], K_DEMO, geometric_only=True)
    got.pop("cam1_from_cam0")
    assert_same(got, want)


@pytest.mark.skipif(not uafusion.with_network, reason="built without LibTorch")
def test_pose_matches_the_cli(cli, demo_images):
    model = uafusion.shipped_file("uafusion_default.pt", "UAFUSION_MODEL")
    if model is None:
        pytest.skip("no shipped model")
    want = run_cli_json(cli, "pose", *demo_images, "--K0", K_FLAG, "--model", model)
    img = [uafusion.read_image(p) for p in demo_images]
    got = uafusion.pose(img[0], img[1], K_DEMO, model=model)
    fused = got.pop("cam1_from_cam0")
    assert_same(got, want)
    np.testing.assert_allclose(fused["R"], np.array(want["R"]), rtol=0, atol=1e-9)


def test_root_sift_gives_what_the_cli_gives_with_root_sift(cli, demo_images):
    want = run_cli_json(cli, "geometric", *demo_images, "--K0", K_FLAG, "--root-sift")
    plain = run_cli_json(cli, "geometric", *demo_images, "--K0", K_FLAG)
    img = [uafusion.read_image(p) for p in demo_images]
    got = uafusion.pose(img[0], img[1], K_DEMO, geometric_only=True, root_sift=True)
    got.pop("cam1_from_cam0")
    assert_same(got, want)
    assert want["theta_g"] != plain["theta_g"]  # the option reached the matcher
    m = uafusion.match(img[0], img[1], root_sift=True)
    assert m["points0"].shape[0] == want["matches"]


def test_matches_from_arrays_equal_the_cli_on_the_same_matches(cli, demo_images, tmp_path):
    img = [uafusion.read_image(p) for p in demo_images]
    m = uafusion.match(img[0], img[1])
    assert m["points0"].shape[0] > 100 and m["num_keypoints0"] >= m["points0"].shape[0]
    # SuperGlue's layout says the same as the matched pairs.
    assert m["keypoints0"].shape == (m["num_keypoints0"], 2) and len(m["matches"]) == len(
        m["keypoints0"])
    idx = np.array(m["matches"])
    np.testing.assert_array_equal(m["keypoints0"][idx > -1], m["points0"])
    np.testing.assert_array_equal(m["keypoints1"][idx[idx > -1]], m["points1"])
    path = tmp_path / "m.txt"
    np.savetxt(path, np.hstack([m["points0"], m["points1"]]), fmt="%.17g")
    want = run_cli_json(cli, "geometric", *demo_images, "--K0", K_FLAG, "--matches", str(path))
    r = uafusion.estimate_relative_pose(m["points0"], m["points1"], K_DEMO, K_DEMO)
    np.testing.assert_allclose(r["theta"], want["theta_g"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(r["lambda"], want["lambda_g"], rtol=1e-9)
    assert r["num_inliers"] == want["inliers"]


def test_images_of_any_layout_match_as_their_packed_copy(demo_images):
    img = [uafusion.read_image(p) for p in demo_images]
    want = uafusion.match(img[0], img[1])
    # A flipped view (negative row stride) and a crop of a bigger image (padded rows).
    flipped = [np.ascontiguousarray(i[::-1])[::-1] for i in img]
    padded = [np.pad(i, ((0, 0), (0, 8), (0, 0)))[:, :-8] for i in img]
    for views in (flipped, padded):
        got = uafusion.match(views[0], views[1])
        np.testing.assert_array_equal(got["points0"], want["points0"])
    grey = [np.ascontiguousarray(i[:, :, 1]) for i in img]
    assert uafusion.match(grey[0][:, ::-1], grey[1][:, ::-1])["points0"].shape[1] == 2


def test_bad_images_raise_the_clis_message(tmp_path):
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 10)
    with pytest.raises(ValueError) as e:
        uafusion.read_image(str(bad))
    assert "bad.png" in str(e.value) and "\n" not in str(e.value)
    with pytest.raises(TypeError, match="uint8"):
        uafusion.match(np.zeros((10, 10)), np.zeros((10, 10)))
    with pytest.raises(ValueError, match="differ in size"):
        uafusion.pose(np.zeros((10, 10), np.uint8), np.zeros((12, 10), np.uint8), K_DEMO,
                      geometric_only=True)


def test_a_calibration_fitted_with_another_ransac_warns(cli, tmp_path):
    """A model that `uafusion calibrate` fitted with lo-ransac (the default): pose() with another
    RANSAC says its geometric scales were fitted on another sigma; with calibrate's own options
    it says nothing."""
    model = uafusion.shipped_file("uafusion_default.pt", "UAFUSION_MODEL")
    if model is None:
        pytest.skip("no shipped model")
    data, out = tmp_path / "set", tmp_path / "calibrated.pt"
    subprocess.run([cli, "synth", "--out", str(data), "--pairs", "20", "--width", "320", "--height",
                    "240", "--seed", "41", "--no-depth", "--quiet"], check=True)
    subprocess.run([cli, "calibrate", "--quiet", "--pairs", str(data / "pairs_with_gt.txt"),
                    "--fit-share", "0.6", "--model", model, "--out", str(out)], check=True,
                   capture_output=True)
    img = [uafusion.read_image(str(data / "images" / ("pair00000_%d.png" % i))) for i in (0, 1)]
    K = {"fx": 277.128, "fy": 277.128, "cx": 159.5, "cy": 119.5}  # synth's 60 degree view
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning with calibrate's own options
        uafusion.pose(img[0], img[1], K, model=str(out))
    with pytest.warns(UserWarning, match=r"calibration was fitted with RANSAC lo-ransac "
                                         r"\(this run: magsac\)") as w:
        uafusion.pose(img[0], img[1], K, model=str(out), ransac="magsac")
    assert any(x.filename == __file__ for x in w)  # at the caller's line
