// The Sampson error of a correspondence under an essential matrix, in pixels, computed from
// normalized coordinates: with x = K x_n, x1^T F x0 = x1_n^T E x0_n and the gradient terms of F
// are those of E divided by each camera's focal lengths, so F is never formed. Signed (its square
// is the first-order squared geometric distance in the joint 4D space of both images).
#pragma once

#include <Eigen/Core>

#include "uafusion/geometry/camera.h"

namespace uafusion {

// The inverse squared focal lengths that turn normalized gradients into pixels.
struct SampsonScale {
  double x0 = 1, y0 = 1, x1 = 1, y1 = 1;  // 1 / fx0^2, 1 / fy0^2, 1 / fx1^2, 1 / fy1^2
  static SampsonScale Of(const Camera& camera0, const Camera& camera1) {
    return {1.0 / (camera0.fx * camera0.fx), 1.0 / (camera0.fy * camera0.fy),
            1.0 / (camera1.fx * camera1.fx), 1.0 / (camera1.fy * camera1.fy)};
  }
};

// x0n, x1n: homogeneous normalized coordinates (K^-1 (u, v, 1)).
inline double SampsonErrorPx(const Eigen::Matrix3d& E, const Eigen::Vector3d& x0n,
                             const Eigen::Vector3d& x1n, const SampsonScale& s) {
  const Eigen::Vector3d a = E * x0n, b = E.transpose() * x1n;
  const double den =
      a.x() * a.x() * s.x1 + a.y() * a.y() * s.y1 + b.x() * b.x() * s.x0 + b.y() * b.y() * s.y0;
  return den > 0.0 ? x1n.dot(a) / std::sqrt(den) : 0.0;
}

// The same, with its derivative with respect to the nine entries of E (row-major).
inline double SampsonErrorPx(const Eigen::Matrix3d& E, const Eigen::Vector3d& x0n,
                             const Eigen::Vector3d& x1n, const SampsonScale& s,
                             Eigen::Matrix<double, 1, 9>* d_dE) {
  const Eigen::Vector3d a = E * x0n, b = E.transpose() * x1n;
  const double den =
      a.x() * a.x() * s.x1 + a.y() * a.y() * s.y1 + b.x() * b.x() * s.x0 + b.y() * b.y() * s.y0;
  if (!(den > 0.0)) {
    d_dE->setZero();
    return 0.0;
  }
  const double num = x1n.dot(a), root = std::sqrt(den);
  const Eigen::Vector3d wa(a.x() * s.x1, a.y() * s.y1, 0.0), wb(b.x() * s.x0, b.y() * s.y0, 0.0);
  // d num / dE_kl = x1_k x0_l; d den / dE_kl = 2 (wa_k x0_l + wb_l x1_k).
  const double c = num / den;
  for (int k = 0; k < 3; ++k)
    for (int l = 0; l < 3; ++l)
      (*d_dE)[3 * k + l] = (x1n[k] * x0n[l] - c * (wa[k] * x0n[l] + wb[l] * x1n[k])) / root;
  return num / root;
}

}  // namespace uafusion
