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

// The terms every form below shares: a = E x0n, b = E^T x1n, the epipolar residual num = x1n^T a
// and den, the squared norm of its image gradient in pixels.
// x0n, x1n: homogeneous normalized coordinates (K^-1 (u, v, 1)).
struct SampsonTerms {
  Eigen::Vector3d a, b;
  double num = 0.0, den = 0.0;
  SampsonTerms(const Eigen::Matrix3d& E, const Eigen::Vector3d& x0n, const Eigen::Vector3d& x1n,
               const SampsonScale& s)
      : a(E * x0n), b(E.transpose() * x1n), num(x1n.dot(a)) {
    den = a.x() * a.x() * s.x1 + a.y() * a.y() * s.y1 + b.x() * b.x() * s.x0 + b.y() * b.y() * s.y0;
  }
};

inline double SampsonErrorPx(const Eigen::Matrix3d& E, const Eigen::Vector3d& x0n,
                             const Eigen::Vector3d& x1n, const SampsonScale& s) {
  const SampsonTerms e(E, x0n, x1n, s);
  return e.den > 0.0 ? e.num / std::sqrt(e.den) : 0.0;
}

// Its square, without the square root: what scoring and inlier tests need.
inline double SquaredSampsonErrorPx(const Eigen::Matrix3d& E, const Eigen::Vector3d& x0n,
                                    const Eigen::Vector3d& x1n, const SampsonScale& s) {
  const SampsonTerms e(E, x0n, x1n, s);
  return e.den > 0.0 ? e.num * e.num / e.den : 0.0;
}

// The signed error with its derivative with respect to the pose at E = [t]x R: a rotation step
// exp([omega]x) R (the first 3) and a translation step t + B delta on the tangent plane of the
// unit sphere (the last 2; B: two unit vectors orthogonal to t). With c = num / den and the half
// gradients of den, wa = (s.x1 a_x, s.y1 a_y, 0) and wb = (s.x0 b_x, s.y0 b_y, 0), the derivative
// with respect to E is rank two, (p x0n^T + x1n q^T) / sqrt(den) with p = x1n - c wa and
// q = -c wb. So a pose direction D of E contributes p^T D x0n + x1n^T D q, and the cross products
// below give that without forming D, for both kinds: [t]x [omega]x R and [B delta]x R.
inline double SampsonErrorPx(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                             const Eigen::Matrix<double, 3, 2>& B, const Eigen::Matrix3d& E,
                             const Eigen::Vector3d& x0n, const Eigen::Vector3d& x1n,
                             const SampsonScale& s, Eigen::Matrix<double, 1, 5>* d_dpose) {
  const SampsonTerms e(E, x0n, x1n, s);
  if (!(e.den > 0.0)) {
    d_dpose->setZero();
    return 0.0;
  }
  const double root = std::sqrt(e.den), c = e.num / e.den;
  const Eigen::Vector3d p(x1n.x() - c * e.a.x() * s.x1, x1n.y() - c * e.a.y() * s.y1, x1n.z());
  const Eigen::Vector3d Rq =
      R.leftCols<2>() * Eigen::Vector2d(-c * e.b.x() * s.x0, -c * e.b.y() * s.y0);
  const Eigen::Vector3d y0 = R * x0n;
  const Eigen::Vector3d rotation = y0.cross(p.cross(t)) + Rq.cross(x1n.cross(t));
  const Eigen::Vector2d translation = B.transpose() * (y0.cross(p) + Rq.cross(x1n));
  const double inv_root = 1.0 / root;
  *d_dpose << rotation.transpose() * inv_root, translation.transpose() * inv_root;
  return e.num / root;
}

}  // namespace uafusion
