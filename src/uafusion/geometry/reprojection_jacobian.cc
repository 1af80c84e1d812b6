#include "uafusion/geometry/reprojection_jacobian.h"

#include <cmath>

namespace uafusion {

namespace {

Eigen::Matrix3d Rx(double a) {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}
Eigen::Matrix3d Ry(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return R;
}
Eigen::Matrix3d Rz(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}
// d Rk(a) / da = [e_k]x Rk(a).
Eigen::Matrix3d Hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

Eigen::Matrix<double, 2, 3> ProjectionJacobian(const Camera& c, const Eigen::Vector3d& Y) {
  const double iz = 1.0 / Y.z();
  Eigen::Matrix<double, 2, 3> J;
  J << c.fx * iz, 0, -c.fx * Y.x() * iz * iz, 0, c.fy * iz, -c.fy * Y.y() * iz * iz;
  return J;
}

}  // namespace

ReprojectionJacobianEvaluator::ReprojectionJacobianEvaluator(const Camera& camera0,
                                                             const Camera& camera1,
                                                             const PoseVector& theta)
    : c0_(camera0), c1_(camera1) {
  const double a = theta[kAlpha], b = theta[kBeta];
  const Eigen::Matrix3d ry = Ry(theta[kYaw]), rx = Rx(theta[kPitch]), rz = Rz(theta[kRoll]);
  R_ = ry * rx * rz;
  // d/d angle of Rk(angle) is [e_k]x Rk(angle).
  dR_yaw_ = Hat(Eigen::Vector3d::UnitY()) * R_;
  dR_pitch_ = ry * Hat(Eigen::Vector3d::UnitX()) * rx * rz;
  dR_roll_ = R_ * Hat(Eigen::Vector3d::UnitZ());
  t_ = UnitTranslationFromAngles<double>(a, b);
  dt_alpha_ << -std::sin(a), std::cos(a) * std::cos(b), std::cos(a) * std::sin(b);
  dt_beta_ << 0.0, -std::sin(a) * std::sin(b), std::sin(a) * std::cos(b);
}

Eigen::Vector4d ReprojectionJacobianEvaluator::Residual(const Eigen::Vector3d& X,
                                                        const Eigen::Vector2d& x0,
                                                        const Eigen::Vector2d& x1) const {
  Eigen::Vector4d r;
  r.head<2>() = c0_.Project(X) - x0;
  r.tail<2>() = c1_.Project(R_ * X + t_) - x1;
  return r;
}

PointJacobian ReprojectionJacobianEvaluator::operator()(const Eigen::Vector3d& X,
                                                        const Eigen::Vector2d& x0,
                                                        const Eigen::Vector2d& x1) const {
  const Eigen::Vector3d Y = R_ * X + t_;
  PointJacobian J;
  J.residual = Residual(X, x0, x1);
  const Eigen::Matrix<double, 2, 3> P0 = ProjectionJacobian(c0_, X);
  const Eigen::Matrix<double, 2, 3> P1 = ProjectionJacobian(c1_, Y);
  Eigen::Matrix<double, 3, 5> dY;
  dY.col(kAlpha) = dt_alpha_;
  dY.col(kBeta) = dt_beta_;
  dY.col(kYaw) = dR_yaw_ * X;
  dY.col(kPitch) = dR_pitch_ * X;
  dY.col(kRoll) = dR_roll_ * X;
  J.d_pose.topRows<2>().setZero();
  J.d_pose.bottomRows<2>() = P1 * dY;
  J.d_point.topRows<2>() = P0;
  J.d_point.bottomRows<2>() = P1 * R_;
  return J;
}

PointJacobian ReprojectionJacobian(const Camera& camera0, const Camera& camera1,
                                   const PoseVector& theta, const Eigen::Vector3d& X,
                                   const Eigen::Vector2d& x0, const Eigen::Vector2d& x1) {
  return ReprojectionJacobianEvaluator(camera0, camera1, theta)(X, x0, x1);
}

}  // namespace uafusion
