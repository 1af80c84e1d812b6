// Reprojection residuals of one point of a plane in both views, in pixels: the two-view BA of a
// planar scene, where each point has 2 degrees of freedom on the plane instead of 3 in space.
//
// The plane is m = n / d in camera 0 (m . X = 1 for X on it); a point is its normalized image
// coordinate u in camera 0, X = (u, 1) / (m . (u, 1)). Then R X + t is proportional to
// (R + t m^T) (u, 1), the calibrated homography, so the residuals stay finite however far the
// plane is, and the pose chart is the one of pose_parameterization.h, as in
// reprojection_cost.h.
#pragma once

#include <ceres/autodiff_cost_function.h>
#include <Eigen/Core>

#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

class PlanarReprojectionCost {
 public:
  PlanarReprojectionCost(const Camera& camera0, const Camera& camera1, const Eigen::Vector2d& x0,
                         const Eigen::Vector2d& x1)
      : c0_(camera0), c1_(camera1), x0_(x0), x1_(x1) {}

  // rotation = (yaw, pitch, roll), translation = (alpha, beta), plane = m, u = normalized
  // coordinate of the point in camera 0.
  template <typename T>
  bool operator()(const T* rotation, const T* translation, const T* plane, const T* u,
                  T* residuals) const {
    const Eigen::Matrix<T, 3, 1> ray(u[0], u[1], T(1));
    const T inverse_depth = plane[0] * ray[0] + plane[1] * ray[1] + plane[2];
    const Eigen::Matrix<T, 3, 1> Y =
        RotationFromEuler(rotation[0], rotation[1], rotation[2]) * ray +
        UnitTranslationFromAngles(translation[0], translation[1]) * inverse_depth;
    residuals[0] = T(c0_.fx) * u[0] + T(c0_.cx) - T(x0_.x());
    residuals[1] = T(c0_.fy) * u[1] + T(c0_.cy) - T(x0_.y());
    residuals[2] = T(c1_.fx) * Y[0] / Y[2] + T(c1_.cx) - T(x1_.x());
    residuals[3] = T(c1_.fy) * Y[1] / Y[2] + T(c1_.cy) - T(x1_.y());
    return true;
  }

  static ceres::CostFunction* Create(const Camera& camera0, const Camera& camera1,
                                     const Eigen::Vector2d& x0, const Eigen::Vector2d& x1) {
    return new ceres::AutoDiffCostFunction<PlanarReprojectionCost, 4, 3, 2, 3, 2>(
        new PlanarReprojectionCost(camera0, camera1, x0, x1));
  }

 private:
  Camera c0_, c1_;
  Eigen::Vector2d x0_, x1_;
};

}  // namespace uafusion
