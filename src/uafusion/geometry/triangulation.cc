#include "uafusion/geometry/triangulation.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>

namespace uafusion {

namespace {

// The unit v minimizing |A v| (A's smallest right singular vector, the DLT's homogeneous point).
// A 4x4 JacobiSVD was the pipeline's largest single cost (11% at n = 500, bench/speed_bench), so
// this runs inverse iteration on A^T A first, 4x faster where it converges: each step shrinks the
// other directions by (sigma_4 / sigma_3)^2, so a well-posed point needs two or three. A point near
// the epipole has its two smallest singular values close (its depth is barely observed) and would
// need many: it gets the SVD, so the result is the SVD's everywhere (to 1e-9). The shift of 1e-14
// of the trace keeps A^T A invertible for noise-free matches (sigma_4 = 0).
Eigen::Vector4d SmallestRightSingularVector(const Eigen::Matrix4d& A) {
  Eigen::Matrix4d M = A.transpose() * A;
  M.diagonal().array() += 1e-14 * M.trace();
  const Eigen::LDLT<Eigen::Matrix4d> ldlt(M);
  Eigen::Vector4d v(0.3, 0.2, 1.0, 0.5);  // any start off the other singular vectors
  v.normalize();
  // Converged where a step moved v by under 1e-13 and at most half the step before (so what is
  // left, a geometric series, is smaller still); else the SVD after kMaxSteps.
  constexpr int kMaxSteps = 8;
  double last = 1.0;
  for (int step = 0; step < kMaxSteps; ++step) {
    Eigen::Vector4d w = ldlt.solve(v).normalized();
    if (w.dot(v) < 0.0) w = -w;
    const double change = (w - v).norm();
    v = w;
    if (change < 1e-13 && change <= 0.5 * last) return v;
    last = change;
  }
  return Eigen::JacobiSVD<Eigen::Matrix4d>(A, Eigen::ComputeFullV).matrixV().col(3);
}

}  // namespace

double ParallaxDeg(const RelativePose& pose, const Eigen::Vector3d& X) {
  // Rays from camera 0's centre (the origin) and from camera 1's centre c1 = -R^T t.
  const Eigen::Vector3d c1 = -pose.R.transpose() * pose.t;
  const Eigen::Vector3d r0 = X.normalized(), r1 = (X - c1).normalized();
  return std::atan2(r0.cross(r1).norm(), r0.dot(r1)) * 180.0 / M_PI;
}

std::optional<TriangulatedPoint> TriangulatePointAnyDepth(const RelativePose& pose,
                                                          const Eigen::Vector2d& n0,
                                                          const Eigen::Vector2d& n1,
                                                          double min_depth) {
  Eigen::Matrix<double, 3, 4> P0 = Eigen::Matrix<double, 3, 4>::Zero();
  P0.leftCols<3>().setIdentity();
  Eigen::Matrix<double, 3, 4> P1;
  P1.leftCols<3>() = pose.R;
  P1.col(3) = pose.t;
  Eigen::Matrix4d A;
  A.row(0) = n0.x() * P0.row(2) - P0.row(0);
  A.row(1) = n0.y() * P0.row(2) - P0.row(1);
  A.row(2) = n1.x() * P1.row(2) - P1.row(0);
  A.row(3) = n1.y() * P1.row(2) - P1.row(1);
  const Eigen::Vector4d Xh = SmallestRightSingularVector(A);
  if (!Xh.allFinite()) return std::nullopt;
  Eigen::Vector3d X;
  constexpr double kFar = 1e6;  // units of |t|: beyond any measurable parallax
  if (std::abs(Xh[3]) * kFar > Xh.head<3>().norm()) {
    X = Xh.head<3>() / Xh[3];
  } else {
    const Eigen::Vector3d ray = n0.homogeneous().normalized();
    X = kFar * ray;
  }
  const Eigen::Vector3d X1 = pose.R * X + pose.t;
  TriangulatedPoint out;
  out.X = X;
  out.parallax_deg = ParallaxDeg(pose, X);
  out.in_front = X.z() > min_depth && X1.z() > min_depth;
  return out;
}

std::optional<TriangulatedPoint> TriangulatePoint(const RelativePose& pose,
                                                  const Eigen::Vector2d& n0,
                                                  const Eigen::Vector2d& n1, double min_depth) {
  auto p = TriangulatePointAnyDepth(pose, n0, n1, min_depth);
  if (!p || !p->in_front || p->X.norm() >= 1e6) return std::nullopt;
  return p;
}

}  // namespace uafusion
