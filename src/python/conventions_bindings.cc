// The conventions of geometry/pose_parameterization.h and the metrics of eval/pose_metrics.h, as
// Python functions: a user's numbers mean what uafusion's do.
#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <Eigen/LU>  // determinant()
#include <cmath>

#include "bindings.h"
#include "numpy_output.h"
#include "uafusion/eval/pose_metrics.h"
#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion::python {

namespace {

void BindCamera(py::module_& m) {
  py::class_<Camera>(m, "Camera", "Pinhole intrinsics in pixels, OpenCV's convention")
      .def(py::init([](double fx, double fy, double cx, double cy) {
             Camera c{fx, fy, cx, cy};
             c.Check();
             return c;
           }),
           py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"))
      .def_readwrite("fx", &Camera::fx)
      .def_readwrite("fy", &Camera::fy)
      .def_readwrite("cx", &Camera::cx)
      .def_readwrite("cy", &Camera::cy)
      .def("K", &Camera::K, "The 3x3 calibration matrix")
      .def("__repr__", [](const Camera& c) {
        return fmt::format("Camera(fx={}, fy={}, cx={}, cy={})", c.fx, c.fy, c.cx, c.cy);
      });
}

RelativePose CheckedPose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  if (!R.allFinite() || !t.allFinite()) throw py::value_error("R and t must be finite");
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-3 || R.determinant() <= 0)
    throw py::value_error("R must be a rotation (orthonormal to 1e-3, det > 0)");
  if (t.norm() == 0.0) throw py::value_error("t must not be zero (its direction is the pose)");
  return {R, t.normalized()};
}

}  // namespace

void BindConventions(py::module_& m) {
  BindCamera(m);
  m.attr("param_names") = py::make_tuple("alpha", "beta", "yaw", "pitch", "roll");
  m.def(
      "theta_from_pose",
      [](const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
        return ThetaFromPose(CheckedPose(R, t));
      },
      py::arg("R"), py::arg("t"),
      "cam1_from_cam0 (x1 = R x0 + t) -> theta = (alpha, beta, yaw, pitch, roll), radians");
  m.def(
      "pose_from_theta",
      [](const PoseVector& theta) {
        if (!theta.allFinite()) throw py::value_error("theta must be finite");
        return PoseDict(PoseFromTheta(theta));
      },
      py::arg("theta"), "theta -> {'R': 3x3, 't': unit 3-vector} of cam1_from_cam0");
  m.def(
      "pose_errors",
      [](const Eigen::Matrix3d& R, const Eigen::Vector3d& t, const Eigen::Matrix3d& R_gt,
         const Eigen::Vector3d& t_gt) {
        const PoseErrors e = ComputePoseErrors(CheckedPose(R, t), CheckedPose(R_gt, t_gt));
        return py::make_tuple(e.rot_deg, e.trans_deg);
      },
      py::arg("R"), py::arg("t"), py::arg("R_gt"), py::arg("t_gt"),
      "(err_R, err_t) in degrees: the angle of R R_gt^T, and the angle between the translation "
      "directions folded as SuperGlue's evaluation does, min(e, 180 - e)");
  m.def(
      "pose_auc",
      [](const std::vector<double>& errors, const std::vector<double>& thresholds) {
        for (double t : thresholds)
          if (!(t > 0) || !std::isfinite(t))
            throw py::value_error("thresholds must be positive and finite");
        for (double e : errors)
          if (!(e >= 0)) throw py::value_error("errors must be non-negative numbers (not NaN)");
        return PoseAuc(errors, thresholds);
      },
      py::arg("errors"), py::arg("thresholds") = std::vector<double>{5, 10, 20},
      "SuperGlue's pose AUC in percent of max(err_R, err_t) per pair (180 for a failure)");
}

}  // namespace uafusion::python
