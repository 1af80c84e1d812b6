"""uafusion.estimate_relative_pose: the geometric pose and its uncertainty from numpy arrays."""
import json
import os
import platform
import subprocess
import sys
import tracemalloc
import warnings

import numpy as np
import pytest

import uafusion
from conftest import K_DEMO, make_scene


def errors(result, s):
    p = result["cam1_from_cam0"]
    return uafusion.pose_errors(p["R"], p["t"], s["R"], s["t"])


def test_recovers_a_known_pose_with_outliers():
    s = make_scene(1, n=400, outliers=0.3)
    r = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], s["K"])
    assert r is not None and r["status"] == "success"
    err_R, err_t = errors(r, s)
    assert err_R < 0.2 and err_t < 1.0
    # The inlier mask finds the outliers it was given.
    mask = r["inlier_mask"]
    assert mask.dtype == bool and mask.shape == (400,)
    assert (mask & s["outlier"]).sum() <= 3
    assert r["num_inliers"] == mask.sum()
    # cam1_from_cam0 and theta say the same thing.
    back = uafusion.pose_from_theta(r["theta"])
    np.testing.assert_allclose(back["R"], r["cam1_from_cam0"]["R"], atol=1e-12)
    assert r["covariance"].shape == (5, 5)
    np.testing.assert_allclose(1.0 / np.diag(r["covariance"]), r["lambda"], rtol=1e-6)
    assert set(r["timings_ms"]) == {"ransac", "refine", "uncertainty", "total"}
    assert r["ransac"]["method"] == "lo-ransac" and r["ransac"]["threshold_px"] == 1.0
    assert r["ransac"]["inliers_in_front"] == r["num_ransac_inliers"]


def test_lo_ransac_reports_its_samples_models_and_cost():
    s = make_scene(2, n=300, outliers=0.3)
    r = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], s["K"], ransac="lo-ransac")
    assert r["status"] == "success"
    rep = r["ransac"]
    assert rep["method"] == "lo-ransac"
    assert rep["iterations"] >= 100 and rep["models"] >= 1 and rep["local_optimizations"] >= 1
    assert rep["inliers"] >= rep["inliers_in_front"] == r["num_ransac_inliers"]
    assert 0.0 < rep["msac_cost_px2"] < rep["inliers"] * rep["threshold_px"] ** 2 + 300


def test_sigma_is_honest_over_seeds():
    # Over 40 seeded scenes the errors of theta fall within 2 sigma about as a Gaussian's do.
    z = []
    for seed in range(40):
        s = make_scene(100 + seed, n=200, noise_px=1.0)
        r = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], s["K"])
        truth = uafusion.theta_from_pose(s["R"], s["t"])
        d = np.angle(np.exp(1j * (r["theta"] - truth)))
        z.extend(d * np.sqrt(r["lambda"]))
    within2 = np.mean(np.abs(np.array(z)) < 2)
    assert 0.8 < within2 <= 1.0, within2


def test_float32_strided_and_camera_forms_give_the_same_pose():
    s = make_scene(2)
    ref = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], s["K"])
    both = np.hstack([s["x0"], s["x1"]])  # columns 0-1 and 2-3: strided views, no copy
    K = s["K"]
    cams = [{"fx": K[0, 0], "fy": K[1, 1], "cx": K[0, 2], "cy": K[1, 2]},
            {"model": "PINHOLE", "width": 640, "height": 480,
             "params": [K[0, 0], K[1, 1], K[0, 2], K[1, 2]]},
            uafusion.Camera(K[0, 0], K[1, 1], K[0, 2], K[1, 2])]
    for cam in cams:
        r = uafusion.estimate_relative_pose(both[:, :2], both[:, 2:], cam, None)
        np.testing.assert_allclose(r["theta"], ref["theta"], atol=1e-12)
    r32 = uafusion.estimate_relative_pose(s["x0"].astype(np.float32), s["x1"].astype(np.float32),
                                          K, K)
    assert np.max(np.abs(r32["theta"] - ref["theta"])) < 1e-3


def test_the_input_arrays_are_not_copied():
    # numpy registers its buffers with tracemalloc: a converted copy of 1.6 MB each would show.
    s = make_scene(3, n=100000, outliers=0.0)
    both = np.hstack([s["x0"], s["x1"]])
    tracemalloc.start()
    uafusion.estimate_relative_pose_result(both[:, :2], both[:, 2:], s["K"], s["K"],
                                           {"ransac": "ransac", "reselect": False})
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak < 0.25 * s["x0"].nbytes, peak


def test_a_planar_scene_takes_the_plane_model_unless_told_not_to():
    s = make_scene(6, n=300, noise_px=1.0, planar=True)
    r = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], s["K"])
    assert r["configuration"] == "planar" and r["planar_model_taken"]
    off = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], s["K"], planar_model=False)
    assert off["configuration"] == "planar" and not off["planar_model_taken"]
    general = make_scene(6, n=300, noise_px=1.0)
    assert not uafusion.estimate_relative_pose(general["x0"], general["x1"], general["K"],
                                               general["K"])["planar_model_taken"]


def test_solver_threads_change_no_result_and_must_be_positive():
    s = make_scene(6, n=300, noise_px=1.0, planar=True)
    one = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], s["K"])
    two = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], s["K"], solver_threads=2)
    assert one["planar_model_taken"] and two["planar_model_taken"]
    assert np.array_equal(one["theta"], two["theta"])
    assert np.array_equal(one["lambda"], two["lambda"])
    with pytest.raises(ValueError, match="num_threads"):
        uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], s["K"], solver_threads=0)


def test_a_planes_twin_is_in_the_result_and_one_of_the_minima_is_the_truth():
    with_twin = 0
    for seed in range(6, 18):
        s = make_scene(seed, n=300, noise_px=1.0, planar=True)
        r = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], s["K"])
        if r is None or not r["minima"]:
            continue
        with_twin += 1
        m = r["minima"]
        assert len(m) >= 2 and r["planar_model_taken"]
        np.testing.assert_array_equal(m[0]["theta"], r["theta"])
        assert abs(sum(x["weight"] for x in m) - 1) < 1e-9
        assert abs(sum(x["selection_weight"] for x in m) - 1) < 1e-9
        assert m[0]["covariance"].shape == (5, 5)
        # the rotation error of the nearest minimum, degrees
        nearest = min(np.degrees(np.arccos(np.clip(
            (np.trace(np.asarray(x["cam1_from_cam0"]["R"]) @ s["R"].T) - 1) / 2, -1, 1))) for x in m)
        assert nearest < 1.0, seed
    # every point on the plane: most of these scenes have a twin that fits alike
    assert with_twin >= 4


def test_parallax_snr_is_the_parallax_in_noise_angles():
    # The rho of the direction's sigma floor: median parallax over the noise angle sigma_px / f.
    s = make_scene(2, n=300, noise_px=0.5)
    r = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], s["K"])
    expected = np.radians(r["median_parallax_deg"]) * 500.0 / r["inlier_sigma_px"]
    assert r["parallax_snr"] == pytest.approx(expected, rel=1e-9)
    assert r["parallax_snr"] > 20.0  # a baseline of 1/4 to 1/8 of the depth: the floor is nil


def test_no_pose_is_none_and_the_result_says_why():
    s = make_scene(4, n=4)
    assert uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], s["K"]) is None
    r = uafusion.estimate_relative_pose_result(s["x0"], s["x1"], s["K"], s["K"])
    assert r["status"] == "too_few_matches" and r["message"]
    assert r["cam1_from_cam0"] is None and r["covariance"] is None


def test_a_consensus_that_chance_explains_is_no_pose():
    # Matches that are all random: RANSAC finds 8 or more that fit one E, and the a-contrario
    # test says chance gives that too; a real scene's consensus is significant by far.
    failed, nfa_of_poses = 0, []
    for seed in range(6):
        s = make_scene(100 + seed, n=40, outliers=1.0)
        r = uafusion.estimate_relative_pose_result(s["x0"], s["x1"], s["K"], s["K"],
                                                   ransac="lo-ransac")
        assert r["status"] != "success"
        if "to tell from chance" in r["message"]:
            failed += 1
            assert r["status"] == "too_few_inliers" and r["log10_nfa"] >= 0.0
        off = uafusion.estimate_relative_pose_result(s["x0"], s["x1"], s["K"], s["K"],
                                                     ransac="lo-ransac", max_log10_nfa=1e9)
        if off["status"] == "success":
            nfa_of_poses.append(off["log10_nfa"])
    assert failed >= 1 and len(nfa_of_poses) == failed
    assert all(nfa >= 0.0 for nfa in nfa_of_poses)  # reported with the test off, too
    good = make_scene(1, n=400, outliers=0.3)
    r = uafusion.estimate_relative_pose(good["x0"], good["x1"], good["K"], good["K"])
    assert r["log10_nfa"] < -100.0
    none = make_scene(4, n=4)
    assert uafusion.estimate_relative_pose_result(none["x0"], none["x1"], none["K"],
                                                  none["K"])["log10_nfa"] is None


def test_a_weak_consensus_keeps_its_pose_unless_the_strict_threshold_is_asked():
    # A few true inliers among many random matches: significant under the default, not under
    # strict_max_log10_nfa; a strong consensus passes both with the same pose.
    assert uafusion.strict_max_log10_nfa == -4.0
    weak = 0
    for seed in range(12):
        s = make_scene(200 + seed, n=40, outliers=0.6)
        r = uafusion.estimate_relative_pose_result(s["x0"], s["x1"], s["K"], s["K"])
        if r["status"] != "success" or r["log10_nfa"] < uafusion.strict_max_log10_nfa:
            continue
        weak += 1
        strict = uafusion.estimate_relative_pose_result(
            s["x0"], s["x1"], s["K"], s["K"], max_log10_nfa=uafusion.strict_max_log10_nfa)
        assert strict["status"] == "too_few_inliers" and "to tell from chance" in strict["message"]
    assert weak >= 1
    good = make_scene(1, n=400, outliers=0.3)
    a = uafusion.estimate_relative_pose(good["x0"], good["x1"], good["K"], good["K"])
    b = uafusion.estimate_relative_pose(good["x0"], good["x1"], good["K"], good["K"],
                                        max_log10_nfa=uafusion.strict_max_log10_nfa)
    assert b is not None and (a["theta"] == b["theta"]).all()


@pytest.mark.parametrize("change, error, words", [
    (lambda a: (a[0][:, :1], a[1], a[2]), ValueError, "N x 2"),
    (lambda a: (a[0].astype(np.int64), a[1], a[2]), TypeError, "float32 or float64"),
    (lambda a: (np.where(np.arange(len(a[0]))[:, None] == 5, np.nan, a[0]), a[1], a[2]),
     ValueError, "row 5 is not finite"),
    (lambda a: (a[0][:10], a[1], a[2]), ValueError, "differ in length"),
    (lambda a: (a[0], a[1], np.eye(3) * 0), ValueError, "pinhole K"),
    (lambda a: (a[0], a[1], {"fx": 1e-300, "fy": 1, "cx": 0, "cy": 0}), ValueError,
     "focal lengths"),
    (lambda a: (a[0], a[1], {"model": "OPENCV", "params": [1] * 8}), ValueError, "undistort"),
    (lambda a: (a[0].tolist(), a[1], a[2]), TypeError, "numpy array"),
])
def test_bad_input_raises_one_line(change, error, words):
    s = make_scene(5)
    x0, x1, K = change((s["x0"], s["x1"], s["K"]))
    with pytest.raises(error, match=words) as e:
        uafusion.estimate_relative_pose(x0, x1, K, None)
    assert "\n" not in str(e.value)


def test_keyword_options_equal_the_options_dict():
    s = make_scene(8, outliers=0.2)
    a = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None,
                                        {"threshold_px": 2.0, "ba_loss": "huber"})
    b = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None, threshold_px=2.0,
                                        ba_loss="huber")
    c = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None)
    np.testing.assert_array_equal(a["theta"], b["theta"])
    assert not np.array_equal(a["theta"], c["theta"])  # the options did change the fit


def test_both_ba_solvers_give_the_same_pose():
    s = make_scene(9, outliers=0.2)
    ours = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None, ba_solver="schur_lm")
    ceres = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None, ba_solver="ceres")
    default = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None)
    np.testing.assert_array_equal(ours["theta"], default["theta"])
    np.testing.assert_allclose(ours["theta"], ceres["theta"], atol=1e-6)
    assert ours["num_inliers"] == ceres["num_inliers"]
    with pytest.raises(ValueError, match="unknown ba_solver 'dense_qr'"):
        uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None, ba_solver="dense_qr")


def test_a_capped_ba_gives_its_pose_unless_told_to_fail():
    s = make_scene(9, outliers=0.2)
    full = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None)
    capped = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None, ba_max_iterations=1)
    assert capped is not None
    R = np.asarray(capped["cam1_from_cam0"]["R"]) @ np.asarray(full["cam1_from_cam0"]["R"]).T
    assert np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))) < 1.0
    strict = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None, ba_max_iterations=1,
                                             unconverged_ba_fails=True)
    assert strict is None


def test_bad_options_raise_with_the_checks_message():
    s = make_scene(6)
    with pytest.raises(ValueError, match=r"scores\[2\] is not finite"):
        scores = np.ones(len(s["x0"]))
        scores[2] = np.inf
        uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None, scores=scores)
    with pytest.raises(ValueError, match="unknown key 'treshold_px'.*threshold_px"):
        uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None, {"treshold_px": 2})
    with pytest.raises(ValueError, match="unknown ransac method 'prosac'"):
        uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None, {"ransac": "prosac"})
    with pytest.raises(ValueError, match="threshold"):
        uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None, {"threshold_px": -1})
    with pytest.raises(TypeError, match="'max_side' has the wrong type"):
        uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None, {"max_side": "big"})


def test_a_sigma_correction_file_is_read_again_once_it_changes(tmp_path):
    shipped = uafusion.shipped_file("geometric_sigma.json")
    if shipped is None:
        pytest.skip("no shipped sigma correction")
    s = make_scene(9)
    path = tmp_path / "sigma.json"
    path.write_bytes(open(shipped, "rb").read())
    first = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None,
                                            sigma_correction=str(path))
    again = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None,
                                            sigma_correction=str(path))
    np.testing.assert_array_equal(first["lambda"], again["lambda"])
    assert first["sigma_correction"] == str(path)  # the result names the correction it carries
    plain = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None,
                                            sigma_correction="none")
    assert plain["sigma_correction"] is None
    path.write_text("{}")  # damaged, and newer: the cached correction must not be used
    st = os.stat(path)
    os.utime(path, (st.st_atime, st.st_mtime + 10))
    with pytest.raises(ValueError, match="sigma_correction"):
        uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None, sigma_correction=str(path))


def test_a_correction_fitted_on_another_ransac_warns():
    shipped = uafusion.shipped_file("geometric_sigma.json")
    if shipped is None:
        pytest.skip("no shipped sigma correction")
    s = make_scene(9)
    with pytest.warns(UserWarning, match="fitted on lo-ransac's poses and this run uses magsac") as w:
        r = uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None, ransac="magsac")
    assert r["sigma_correction"] == shipped  # used all the same: the warning says what it means
    assert w[0].filename == __file__  # it names the caller's line, not the package's
    with pytest.warns(UserWarning) as w:  # another entry point, one wrapper less deep
        uafusion.estimate_relative_pose_result(s["x0"], s["x1"], s["K"], None, ransac="magsac")
    assert w[0].filename == __file__
    with pytest.raises(ValueError, match="threshold"):  # a bad call is an error before a warning
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None, ransac="magsac",
                                            threshold_px=-1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the default RANSAC, or no correction: nothing to say
        uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None)
        uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None, ransac="magsac",
                                        sigma_correction="none")
        with pytest.raises(UserWarning):  # warnings as errors: the call raises, nothing leaks
            uafusion.estimate_relative_pose(s["x0"], s["x1"], s["K"], None, ransac="magsac")


KEEP_FREED_MEMORY = r"""
import ctypes, json, sys
import numpy as np
import uafusion


class MallInfo2(ctypes.Structure):
    _fields_ = [(n, ctypes.c_size_t) for n in ("arena", "ordblks", "smblks", "hblks", "hblkhd",
                                               "usmblks", "fsmblks", "uordblks", "fordblks",
                                               "keepcost")]


libc = ctypes.CDLL("libc.so.6")
libc.mallinfo2.restype = MallInfo2


def mapped_while_holding(nbytes):
    # glibc's mmapped bytes while an array of nbytes is alive
    a = np.ones(nbytes, np.uint8)
    mapped = libc.mallinfo2().hblkhd
    del a
    return mapped


img = [uafusion.read_image(p) for p in sys.argv[1:3]]
K = np.array([[554.2562584, 0, 319.5], [0, 554.2562584, 239.5], [0, 0, 1]])
base = libc.mallinfo2().hblkhd
mapped_before = mapped_while_holding(24 << 20) - base
kept = uafusion.keep_freed_memory()
# Larger than the block before: freeing a mapped block raises glibc's own threshold to its size.
mapped_after = mapped_while_holding(30 << 20) - libc.mallinfo2().hblkhd
runs = [uafusion.pose(img[0], img[1], K, geometric_only=True) for _ in range(2)]
print(json.dumps({"kept": kept, "mapped_before": mapped_before, "mapped_after": mapped_after,
                  "theta": [r["theta_g"] for r in runs], "inliers": [r["inliers"] for r in runs]}))
"""


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="glibc's allocator only")
def test_keep_freed_memory_keeps_large_blocks_in_the_heap_and_changes_no_pose(demo_images):
    """In a process of its own, since it retunes that process's allocator for good: a 24 MiB
    block is a fresh mapping before, a 30 MiB one comes from the heap after, and the pose is the
    one the same pair gives in a process that never called it."""
    env = dict(os.environ)
    if os.environ.get("UAFUSION_PYTHON_PATH"):
        env["PYTHONPATH"] = os.environ["UAFUSION_PYTHON_PATH"]
    out = subprocess.run([sys.executable, "-c", KEEP_FREED_MEMORY, *demo_images], env=env,
                         check=True, capture_output=True, text=True).stdout
    got = json.loads(out.strip().splitlines()[-1])
    assert got["kept"] is True
    assert got["mapped_before"] >= 24 << 20  # glibc's default: a block this large is mapped
    assert got["mapped_after"] == 0           # kept: from the heap, where freeing leaves it
    img = [uafusion.read_image(p) for p in demo_images]
    want = uafusion.pose(img[0], img[1], K_DEMO, geometric_only=True)
    for theta, inliers in zip(got["theta"], got["inliers"]):
        assert theta == want["theta_g"]
        assert inliers == want["inliers"]
