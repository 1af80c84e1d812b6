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

// Its square, without the square root: what scoring and inlier tests need.
inline double SquaredSampsonErrorPx(const Eigen::Matrix3d& E, const Eigen::Vector3d& x0n,
                                    const Eigen::Vector3d& x1n, const SampsonScale& s) {
  const Eigen::Vector3d a = E * x0n, b = E.transpose() * x1n;
  const double den =
      a.x() * a.x() * s.x1 + a.y() * a.y() * s.y1 + b.x() * b.x() * s.x0 + b.y() * b.y() * s.y0;
  const double num = x1n.dot(a);
  return den > 0.0 ? num * num / den : 0.0;
}

// The same, with its derivative with respect to the pose at E = [t]x R: a rotation step
// exp([omega]x) R (the first 3) and a translation step t + B delta on the tangent plane of the
// unit sphere (the last 2; B: two unit vectors orthogonal to t). The derivative with respect to
// E is rank two, (p x0^T + x1 q^T) / root with p = x1 - c wa and q = -c wb, so each pose
// direction D of E contributes p^T D x0 + x1^T D q, which the cross products below give without
// forming D: [t]x [omega]x R and [B delta]x R are the two kinds of D.
inline double SampsonErrorPx(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                             const Eigen::Matrix<double, 3, 2>& B, const Eigen::Matrix3d& E,
                             const Eigen::Vector3d& x0n, const Eigen::Vector3d& x1n,
                             const SampsonScale& s, Eigen::Matrix<double, 1, 5>* d_dpose) {
  const Eigen::Vector3d a = E * x0n, b = E.transpose() * x1n;
  const double den =
      a.x() * a.x() * s.x1 + a.y() * a.y() * s.y1 + b.x() * b.x() * s.x0 + b.y() * b.y() * s.y0;
  if (!(den > 0.0)) {
    d_dpose->setZero();
    return 0.0;
  }
  const double num = x1n.dot(a), root = std::sqrt(den), c = num / den;
  const Eigen::Vector3d p(x1n.x() - c * a.x() * s.x1, x1n.y() - c * a.y() * s.y1, x1n.z());
  const Eigen::Vector3d Rq =
      R.leftCols<2>() * Eigen::Vector2d(-c * b.x() * s.x0, -c * b.y() * s.y0);
  const Eigen::Vector3d y0 = R * x0n;
  const Eigen::Vector3d rotation = y0.cross(p.cross(t)) + Rq.cross(x1n.cross(t));
  const Eigen::Vector2d translation = B.transpose() * (y0.cross(p) + Rq.cross(x1n));
  const double inv_root = 1.0 / root;
  *d_dpose << rotation.transpose() * inv_root, translation.transpose() * inv_root;
  return num / root;
}

}  // namespace uafusion
