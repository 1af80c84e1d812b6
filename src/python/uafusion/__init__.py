"""uafusion: the relative pose of two calibrated cameras with an honest uncertainty.

The geometric solver (5-point RANSAC, two-view bundle adjustment, Schur-complement uncertainty)
fused with a neural network's prediction, each weighted by its own uncertainty: UA-Fusion
(Zhuang & Chandraker, CVPR 2021). The conventions are uafusion's and OpenCV's:

* ``cam1_from_cam0 = {'R', 't'}``: a point x0 in camera 0 is ``x1 = R @ x0 + t`` in camera 1
  (OpenCV's recoverPose, the SuperGlue pairs file's T_0to1); ``t`` is a unit vector.
* ``theta = (alpha, beta, yaw, pitch, roll)`` in radians: ``t = (cos a, sin a cos b,
  sin a sin b)`` and ``R = Ry(yaw) Rx(pitch) Rz(roll)``; ``lambda`` holds their inverse
  variances (1/rad^2) and ``covariance`` their 5x5 covariance.
* Cameras are pinhole K in pixels: a 3x3 array, ``{'fx','fy','cx','cy'}``, a PoseLib/pycolmap
  dict ``{'model': 'PINHOLE', 'params': [fx, fy, cx, cy]}`` or ``uafusion.Camera``.

Bad input raises ``ValueError`` (or ``TypeError``) with the CLI's one-line message. Every
computation releases the GIL, so threads solve pairs in parallel.
"""

import os as _os

from . import _uafusion
from ._uafusion import (Camera, keep_freed_memory, param_names, pose_auc, pose_errors,
                        pose_from_theta, read_image, read_pairs_file, strict_max_log10_nfa,
                        theta_from_pose, with_network)
from ._paths import MODEL_DIRS as _MODEL_DIRS

__all__ = ["Camera", "Model", "estimate_relative_pose", "estimate_relative_pose_result", "fuse",
           "keep_freed_memory", "match", "param_names", "pose", "pose_auc", "pose_errors",
           "pose_from_theta", "read_image", "read_pairs_file", "shipped_file",
           "strict_max_log10_nfa", "theta_from_pose", "with_network"]


def shipped_file(name, env_var=None):
    """Where a file uafusion ships (models/NAME) is: $env_var when set, else the build tree's or
    the installed models/ folder; None when there is none."""
    if env_var and _os.environ.get(env_var):
        return _os.environ[env_var]
    for d in _MODEL_DIRS:
        p = _os.path.join(d, name)
        if _os.path.exists(p):
            return p
    return None


def _shipped_correction():
    return shipped_file("geometric_sigma.json", "UAFUSION_SIGMA_CORRECTION") or ""


def _options(options, keywords):
    """An options dict and keyword options, merged (a keyword wins)."""
    if not keywords:
        return options
    if options is not None and not isinstance(options, dict):
        raise TypeError("options must be a dict (or None for the defaults)")
    return {**(options or {}), **keywords}


def estimate_relative_pose_result(points0, points1, camera0, camera1=None, options=None,
                                  scores=None, **keywords):
    """Like estimate_relative_pose, but always a dict: on failure ``status`` and ``message``
    say why, and the pose fields are None."""
    return _uafusion._estimate_relative_pose(points0, points1, camera0, camera1,
                                             _options(options, keywords), scores,
                                             _shipped_correction())


def estimate_relative_pose(points0, points1, camera0, camera1, options=None, scores=None,
                           **keywords):
    """The geometric relative pose and its uncertainty from N x 2 pixel correspondences.

    points0, points1: N x 2 float32 or float64 arrays (any strides; read in place), pixels of
    image 0 and image 1. camera0, camera1: pinhole cameras (see the module's help; camera1 None
    means camera0). options: a dict of the CLI's flags (max_side, max_features, ratio, root_sift,
    ransac, threshold_px, confidence, ba_loss, ba_solver, ba_max_iterations, unconverged_ba_fails,
    reselect, planar_model, solver_threads, unscaled, sigma_correction, min_inliers,
    max_log10_nfa), or the same as keyword arguments. solver_threads (default 1): threads for
    the plane model's independent fits; the result does not depend on it. scores: optional
    length-N match confidences (higher is better).

    Returns None when there is no pose (estimate_relative_pose_result says why), else a dict:
    cam1_from_cam0 {'R', 't'}, theta, lambda (1/rad^2), covariance (5x5, or None when not
    valid), inlier_mask, num_inliers, num_matches, status, configuration (general, planar,
    low_parallax), planar_model_taken (the pose and sigma are the plane model's), uncertainty (valid, ill_conditioned, points_ill_conditioned, rank_deficient,
    condition_number), sigma_scale, sigma_correction (the geometric sigma correction in use: its
    file, or None for the first-order sigma), h_ratio, median_parallax_deg, parallax_snr (that
    parallax in noise angles, the rho of sigma's floor on the direction), log10_nfa (the
    a-contrario significance of the consensus: a pose needs it below max_log10_nfa, 0 by
    default; at or above strict_max_log10_nfa, -4, it is a weak consensus, often wrong on real
    pairs with repeated texture, which max_log10_nfa=strict_max_log10_nfa refuses),
    timings_ms.
    """
    r = estimate_relative_pose_result(points0, points1, camera0, camera1, options, scores,
                                      **keywords)
    return r if r["status"] == "success" else None


def match(image0, image1, options=None, **keywords):
    """SIFT keypoints matched with Lowe's ratio test and a mutual check, on 8-bit images
    (H x W grey or H x W x 3 BGR, as cv2.imread gives them). A dict: keypoints0, keypoints1
    (every keypoint, N0 x 2 and N1 x 2 pixels), matches (N0: the index in keypoints1 or -1, as
    SuperGlue writes it), points0, points1 (the matched pairs, M x 2), scores, num_keypoints0,
    num_keypoints1, time_ms. options (or keywords): max_features, ratio, root_sift (RootSIFT
    descriptors: L1-normalized and square-rooted, as COLMAP matches them)."""
    return _uafusion._match(image0, image1, _options(options, keywords))


if with_network:
    from ._uafusion import fuse

    class Model:
        """A uafusion model file (the network and its fusion settings)."""

        def __init__(self, native):
            self._native = native

        @staticmethod
        def load(path=None):
            """The model at path; None: the shipped one ($UAFUSION_MODEL, else
            models/uafusion_default.pt). ValueError when it is missing or damaged."""
            if path is None:
                path = shipped_file("uafusion_default.pt", "UAFUSION_MODEL")
                if path is None:
                    raise ValueError("no shipped model found (set UAFUSION_MODEL or give a path)")
            return Model(_uafusion.Model._load(_os.fspath(path)))

        @property
        def path(self):
            return self._native.path

        def info(self):
            """path, config (as stored in the file), calibrated, sha256."""
            return self._native.info()

        def __repr__(self):
            return "uafusion.Model(%r)" % self.path

    _default_model = None

    def pose(image0, image1, K0, K1=None, matches=None, model=None, options=None,
             geometric_only=False, **keywords):
        """The main job, as `uafusion pose --json`: the geometric, network and fused estimates.

        image0, image1: 8-bit numpy images (grey or BGR). K0, K1: cameras (K1 None: K0).
        matches: None (SIFT), a .txt/.npz path, (points0, points1), or a dict of them.
        model: a Model or a path (None: the shipped model; without one, the geometric pose
        alone, with a note, as the CLI gives it). options (or keywords): the
        pipeline's, as for estimate_relative_pose. Returns the same record as
        `pose --json` (theta_g, lambda_g, theta_d, lambda_d, theta_f, lambda_f, weight_g, R, t,
        covariance_f, pose_source, gate, ...) with cam1_from_cam0 {'R', 't'} as numpy arrays.
        """
        global _default_model
        native = None
        if not geometric_only:
            if model is None and _default_model is None and shipped_file(
                    "uafusion_default.pt", "UAFUSION_MODEL") is not None:
                _default_model = Model.load()
            if model is None:  # as the CLI: without a shipped model, the geometric pose alone
                model = _default_model
            elif not isinstance(model, Model):
                model = Model.load(model)
            native = model._native if model is not None else None
        r = _uafusion._pose(image0, image1, K0, K1, matches, native,
                            _options(options, keywords), _shipped_correction())
        if "R" in r:
            import numpy as np
            r["cam1_from_cam0"] = {"R": np.array(r["R"]), "t": np.array(r["t"])}
        return r
