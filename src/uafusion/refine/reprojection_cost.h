// Reprojection residuals of one 3D point in both views, in pixels (the paper's Eq. 1), with the
// minimal pose chart of pose_parameterization.h: theta_R = (yaw, pitch, roll), theta_t =
// (alpha, beta). Camera 0 is fixed at [I | 0], so residuals 0-1 depend on the point alone.
#pragma once

#include <ceres/autodiff_cost_function.h>
#include <Eigen/Core>

#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

class TwoViewReprojectionCost {
 public:
  TwoViewReprojectionCost(const Camera& camera0, const Camera& camera1, const Eigen::Vector2d& x0,
                          const Eigen::Vector2d& x1)
      : c0_(camera0), c1_(camera1), x0_(x0), x1_(x1) {}

  // rotation = (yaw, pitch, roll), translation = (alpha, beta), point = X in camera 0.
  template <typename T>
  bool operator()(const T* rotation, const T* translation, const T* point, T* residuals) const {
    const Eigen::Matrix<T, 3, 1> X(point[0], point[1], point[2]);
    const Eigen::Matrix<T, 3, 1> Y = RotationFromEuler(rotation[0], rotation[1], rotation[2]) * X +
                                     UnitTranslationFromAngles(translation[0], translation[1]);
    residuals[0] = T(c0_.fx) * X[0] / X[2] + T(c0_.cx) - T(x0_.x());
    residuals[1] = T(c0_.fy) * X[1] / X[2] + T(c0_.cy) - T(x0_.y());
    residuals[2] = T(c1_.fx) * Y[0] / Y[2] + T(c1_.cx) - T(x1_.x());
    residuals[3] = T(c1_.fy) * Y[1] / Y[2] + T(c1_.cy) - T(x1_.y());
    return true;
  }

  static ceres::CostFunction* Create(const Camera& camera0, const Camera& camera1,
                                     const Eigen::Vector2d& x0, const Eigen::Vector2d& x1) {
    return new ceres::AutoDiffCostFunction<TwoViewReprojectionCost, 4, 3, 2, 3>(
        new TwoViewReprojectionCost(camera0, camera1, x0, x1));
  }

 private:
  Camera c0_, c1_;
  Eigen::Vector2d x0_, x1_;
};

}  // namespace uafusion
