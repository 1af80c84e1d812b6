// Analytic Jacobian of the two-view reprojection residuals (refine/reprojection_cost.h's
// TwoViewReprojectionCost, checked against it in tests/geometry), for the project's own BA
// (refine/two_view_lm.h) and the uncertainty (uncertainty/): autodiff through Ceres would cost
// several times more.
#pragma once

#include <Eigen/Core>

#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

struct PointJacobian {
  // d residuals (4: x0, y0, x1, y1 in pixels) / d theta (alpha, beta, yaw, pitch, roll).
  // Rows 0-1 are zero: camera 0 is fixed.
  Eigen::Matrix<double, 4, 5> d_pose;
  Eigen::Matrix<double, 4, 3> d_point;  // d residuals / d X (camera 0 frame)
  Eigen::Vector4d residual;             // the residuals themselves, pixels
};

// Evaluates the Jacobian of many points at one pose: the pose's trigonometry is done once.
class ReprojectionJacobianEvaluator {
 public:
  ReprojectionJacobianEvaluator(const Camera& camera0, const Camera& camera1,
                                const PoseVector& theta);
  PointJacobian operator()(const Eigen::Vector3d& X, const Eigen::Vector2d& x0,
                           const Eigen::Vector2d& x1) const;
  // The residuals alone (x0, y0, x1, y1 in pixels), for a cost without the Jacobian.
  Eigen::Vector4d Residual(const Eigen::Vector3d& X, const Eigen::Vector2d& x0,
                           const Eigen::Vector2d& x1) const;

 private:
  Camera c0_, c1_;
  Eigen::Matrix3d R_, dR_yaw_, dR_pitch_, dR_roll_;
  Eigen::Vector3d t_, dt_alpha_, dt_beta_;
};

PointJacobian ReprojectionJacobian(const Camera& camera0, const Camera& camera1,
                                   const PoseVector& theta, const Eigen::Vector3d& X,
                                   const Eigen::Vector2d& x0, const Eigen::Vector2d& x1);

}  // namespace uafusion
