// The cross-product matrix: Skew(a) b = a x b, so that an essential matrix is Skew(t) R.
#pragma once

#include <Eigen/Core>

namespace uafusion {

inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

}  // namespace uafusion
