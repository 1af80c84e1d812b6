"""The conventions, metrics, fusion and readers the module exposes."""
import numpy as np
import pytest

import uafusion
from conftest import rotation


def test_theta_round_trip_and_the_stated_convention():
    R = rotation(0.3, -0.2, 0.1)
    t = np.array([0.2, -0.3, 0.9])
    theta = uafusion.theta_from_pose(R, t)
    alpha, beta, yaw, pitch, roll = theta
    np.testing.assert_allclose([yaw, pitch, roll], [0.3, -0.2, 0.1], atol=1e-12)
    u = t / np.linalg.norm(t)
    np.testing.assert_allclose(
        [np.cos(alpha), np.sin(alpha) * np.cos(beta), np.sin(alpha) * np.sin(beta)], u, atol=1e-12)
    back = uafusion.pose_from_theta(theta)
    np.testing.assert_allclose(back["R"], R, atol=1e-12)
    np.testing.assert_allclose(back["t"], u, atol=1e-12)
    assert uafusion.param_names == ("alpha", "beta", "yaw", "pitch", "roll")


def test_pose_errors_fold_the_translation_sign():
    R = rotation(0.1, 0, 0)
    err_R, err_t = uafusion.pose_errors(R, [0, 0, -1], np.eye(3), [0, 0, 1])
    assert err_R == pytest.approx(np.degrees(0.1))
    assert err_t == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(ValueError, match="rotation"):
        uafusion.pose_errors(np.ones((3, 3)), [0, 0, 1], np.eye(3), [0, 0, 1])


def test_pose_auc_by_hand():
    # Errors 0 and 10 degrees: SuperGlue's recall curve is 1/2 from 0 on, rises linearly to 1 at
    # 10 and stays there. AUC@5 = 2.5 / 5, AUC@10 = 5 / 10, AUC@20 = (7.5 + 10) / 20.
    auc5, auc10, auc20 = uafusion.pose_auc([0.0, 10.0])
    assert auc5 == pytest.approx(50.0)
    assert auc10 == pytest.approx(50.0)
    assert auc20 == pytest.approx(87.5)
    with pytest.raises(ValueError):
        uafusion.pose_auc([float("nan")])


@pytest.mark.skipif(not uafusion.with_network, reason="built without LibTorch")
def test_fuse_is_bayes_per_parameter_and_circular():
    tg = np.array([1.0, 3.1, 0.1, 0.0, 0.2])
    td = np.array([1.2, -3.1, 0.3, 0.0, 0.2])
    lg = np.array([1.0, 1.0, 3.0, 1.0, 0.0])
    ld = np.array([1.0, 1.0, 1.0, 1.0, 2.0])
    f = uafusion.fuse(tg, lg, td, ld)
    np.testing.assert_allclose(f["lambda_f"], lg + ld, rtol=1e-9)
    assert f["theta_f"][0] == pytest.approx(1.1)
    assert abs(abs(f["theta_f"][1]) - np.pi) < 1e-9  # 3.1 and -3.1 meet at pi, not at 0
    assert f["theta_f"][2] == pytest.approx(0.15)
    assert f["weight_g"][4] == pytest.approx(0.0, abs=1e-12)  # lambda_g = 0: the network's
    with pytest.raises(ValueError, match=">= 0"):
        uafusion.fuse(tg, -lg, td, ld)


def test_read_pairs_file(tmp_path):
    K = "500 0 320 0 500 240 0 0 1"
    T = "1 0 0 0.1 0 1 0 0 0 0 1 0 0 0 0 1"
    (tmp_path / "pairs.txt").write_text("# a comment\na.png b.png 0 1 %s %s %s\n" % (K, K, T))
    pairs = uafusion.read_pairs_file(str(tmp_path / "pairs.txt"))
    assert len(pairs) == 1 and pairs[0]["line"] == 2 and pairs[0]["rot1"] == 1
    assert pairs[0]["image0"].endswith("a.png")
    np.testing.assert_allclose(pairs[0]["cam1_from_cam0"][0, 3], 0.1)
    (tmp_path / "bad.txt").write_text("a.png b.png 0 1 %s\n" % K)
    with pytest.raises(ValueError, match="bad.txt:1"):
        uafusion.read_pairs_file(str(tmp_path / "bad.txt"))


def test_help_documents_the_api():
    doc = uafusion.estimate_relative_pose.__doc__
    assert "points0" in doc and "cam1_from_cam0" in doc and "covariance" in doc
