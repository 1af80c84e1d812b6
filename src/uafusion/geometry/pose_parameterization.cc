#include "uafusion/geometry/pose_parameterization.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>

namespace uafusion {

Eigen::Matrix3d RotationFromEuler(const EulerAngles& e) {
  return RotationFromEuler<double>(e.yaw, e.pitch, e.roll);
}

EulerAngles EulerFromRotation(const Eigen::Matrix3d& R) {
  EulerAngles e;
  const double sp = std::clamp(-R(1, 2), -1.0, 1.0);
  // cos(pitch) from the two other entries of row 1 is better conditioned near +-pi/2 than
  // sqrt(1 - sp^2).
  const double cp = std::hypot(R(1, 0), R(1, 1));
  e.pitch = std::atan2(sp, cp);
  if (cp > 1e-12) {
    e.yaw = std::atan2(R(0, 2), R(2, 2));
    e.roll = std::atan2(R(1, 0), R(1, 1));
  } else {
    // Gimbal lock: only yaw -+ roll is defined; put it all in yaw.
    e.roll = 0.0;
    e.yaw = sp > 0 ? std::atan2(R(0, 1), R(0, 0)) : std::atan2(-R(0, 1), R(0, 0));
  }
  return e;
}

Eigen::Vector3d UnitTranslationFromAngles(const TranslationAngles& a) {
  return UnitTranslationFromAngles<double>(a.alpha, a.beta);
}

TranslationAngles TranslationAnglesFromVector(const Eigen::Vector3d& t) {
  TranslationAngles a;
  const double yz = std::hypot(t.y(), t.z());
  a.alpha = std::atan2(yz, t.x());  // in [0, pi], accurate at both poles unlike acos
  a.beta = yz > 0.0 ? std::atan2(t.z(), t.y()) : 0.0;
  if (a.beta == -M_PI) a.beta = M_PI;
  return a;
}

PoseVector ThetaFromPose(const RelativePose& pose) {
  const TranslationAngles ta = TranslationAnglesFromVector(pose.t);
  const EulerAngles e = EulerFromRotation(pose.R);
  PoseVector theta;
  theta << ta.alpha, ta.beta, e.yaw, e.pitch, e.roll;
  return theta;
}

RelativePose PoseFromTheta(const PoseVector& theta) {
  RelativePose pose;
  pose.R = RotationFromEuler<double>(theta[kYaw], theta[kPitch], theta[kRoll]);
  pose.t = UnitTranslationFromAngles<double>(theta[kAlpha], theta[kBeta]);
  return pose;
}

double WrapAngle(double a) {
  double w = std::remainder(a, 2.0 * M_PI);  // in [-pi, pi]
  if (w <= -M_PI) w += 2.0 * M_PI;
  return w;
}

TranslationAngles CanonicalTranslationAngles(double alpha, double beta) {
  // t(-a, b) = t(a, b + pi), and alpha is 2*pi periodic.
  double a = WrapAngle(alpha);
  double b = beta;
  if (a < 0.0) {
    a = -a;
    b += M_PI;
  }
  return {a, WrapAngle(b)};
}

double CircularNearestNeighbor(double a, double reference) {
  double best = a;
  for (int k = -1; k <= 1; ++k) {
    const double c = a + 2.0 * M_PI * k;
    if (std::abs(c - reference) < std::abs(best - reference)) best = c;
  }
  return best;
}

PoseVector ThetaDifference(const PoseVector& theta_a, const PoseVector& theta_b) {
  PoseVector d = theta_b - theta_a;
  for (int i = kBeta; i < kNumPoseParams; ++i) d[i] = WrapAngle(d[i]);
  return d;
}

double RotationErrorDeg(const Eigen::Matrix3d& R_est, const Eigen::Matrix3d& R_gt) {
  const Eigen::Matrix3d dR = R_est * R_gt.transpose();
  // The angle from the skew part (sin) and the trace (cos) together stays accurate near 0 and
  // near 180 degrees, where acos of the trace alone loses half the digits.
  const Eigen::Vector3d w(dR(2, 1) - dR(1, 2), dR(0, 2) - dR(2, 0), dR(1, 0) - dR(0, 1));
  const double angle = std::atan2(0.5 * w.norm(), 0.5 * (dR.trace() - 1.0));
  return angle * 180.0 / M_PI;
}

double TranslationAngleErrorDeg(const Eigen::Vector3d& t_est, const Eigen::Vector3d& t_gt) {
  const double n = t_est.norm() * t_gt.norm();
  if (!(n > 1e-12)) return std::numeric_limits<double>::quiet_NaN();
  const double s = t_est.cross(t_gt).norm();
  const double c = t_est.dot(t_gt);
  return std::atan2(s, c) * 180.0 / M_PI;
}

}  // namespace uafusion
