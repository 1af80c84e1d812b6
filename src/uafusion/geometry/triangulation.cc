#include "uafusion/geometry/triangulation.h"

#include <Eigen/Geometry>
#include <Eigen/Jacobi>
#include <Eigen/SVD>
#include <cmath>
#include <limits>

namespace uafusion {

namespace {

// A = Q R by Givens rotations, skipping the entries that are zero already: for the DLT's A,
// camera 0's two rows are in triangular form, so five rotations of the six remain. A QR, unlike
// A^T A, keeps the SVD's accuracy on a point near the epipole (A^T A squares its condition
// number).
Eigen::Matrix4d GivensR(const Eigen::Matrix4d& A) {
  Eigen::Matrix4d R = A;
  Eigen::JacobiRotation<double> g;
  for (int j = 0; j < 3; ++j)
    for (int row = j + 1; row < 4; ++row) {
      if (R(row, j) == 0.0) continue;
      g.makeGivens(R(j, j), R(row, j));
      R.applyOnTheLeft(j, row, g.adjoint());
      R(row, j) = 0.0;
    }
  // A zero pivot (noise-free matches: sigma_4 = 0) becomes a tiny one, which the iteration
  // below turns into its answer in one step.
  const double tiny = 1e-15 * R.cwiseAbs().maxCoeff();
  for (int k = 0; k < 4; ++k)
    if (std::abs(R(k, k)) < tiny) R(k, k) = std::copysign(tiny, R(k, k));
  return R;
}

}  // namespace

// A 4x4 JacobiSVD was the pipeline's largest single cost (11% at n = 500, bench/speed_bench).
// Inverse iteration, v <- (R^T R)^-1 v normalized, shrinks the other directions by
// (sigma_4 / sigma_3)^2 a step, so a well-posed point needs two or three; a point near the
// epipole has its two smallest singular values close (its depth is barely observed) and gets the
// SVD.
Eigen::Vector4d DltNullVector(const Eigen::Matrix4d& A, bool* by_svd) {
  if (by_svd) *by_svd = false;
  if (!A.allFinite()) return Eigen::Vector4d::Constant(std::numeric_limits<double>::quiet_NaN());
  const Eigen::Matrix4d R = GivensR(A);
  Eigen::Vector4d v(0.3, 0.2, 1.0, 0.5);  // any start off the other singular vectors
  v.normalize();
  // Converged where a step moved v by under 1e-13 and at most half the step before (so what is
  // left, a geometric series, is smaller still).
  constexpr int kMaxSteps = 8;
  double last = 1.0;
  for (int step = 0; step < kMaxSteps; ++step) {
    const Eigen::Vector4d y = R.triangularView<Eigen::Upper>().transpose().solve(v);
    Eigen::Vector4d w = R.triangularView<Eigen::Upper>().solve(y).normalized();
    if (w.dot(v) < 0.0) w = -w;
    const double change = (w - v).norm();
    v = w;
    if (change < 1e-13 && change <= 0.5 * last) return v;
    last = change;
  }
  if (by_svd) *by_svd = true;
  return Eigen::JacobiSVD<Eigen::Matrix4d>(A, Eigen::ComputeFullV).matrixV().col(3);
}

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
  const Eigen::Vector4d Xh = DltNullVector(A);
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
