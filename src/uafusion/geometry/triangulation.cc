#include "uafusion/geometry/triangulation.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>

namespace uafusion {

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
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d Xh = svd.matrixV().col(3);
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
