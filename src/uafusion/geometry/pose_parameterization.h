// The one place where every pose convention of uafusion is written down.
//
// Frames. A relative pose is cam1_from_cam0 = [R | t]: a point with coordinates x0 in camera 0
// has coordinates x1 = R * x0 + t in camera 1. Camera 0 is the reference, P0 = K0 [I | 0], and
// P1 = K1 [R | t]. This is OpenCV's recoverPose convention and the SuperGlue pairs file's
// T_0to1. Cameras use OpenCV axes: x right, y down, z forward (the optical axis).
//
// Rotation: Euler angles (yaw, pitch, roll) in radians,
//   R = Ry(yaw) * Rx(pitch) * Rz(roll),
// yaw about the camera's y axis (image down, the "vertical" axis), pitch about its x axis
// (image right), roll about its z axis (the optical axis). Rk(a) is the right-handed rotation by
// angle a about axis k. Ranges: yaw, roll in (-pi, pi], pitch in [-pi/2, pi/2]. The chart is
// singular at pitch = +-pi/2 (gimbal lock), far from any pair of views that overlap.
//
// Translation direction: the unit vector
//   t(alpha, beta) = (cos alpha, sin alpha cos beta, sin alpha sin beta),
// with alpha in [0, pi] and beta in (-pi, pi], radians (the paper's Eq. 9). alpha is the angle
// between t and the camera x axis, so forward motion (t along z) is alpha = pi/2, beta = +-pi/2.
// The chart is singular at alpha = 0 or pi (t along +-x, pure sideways motion), where beta is
// undefined; there FromUnitTranslation returns beta = 0.
//
// The parameter vector theta used everywhere (BA, uncertainty, fusion, JSON) is, in this order:
//   theta = (alpha, beta, yaw, pitch, roll).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>

namespace uafusion {

// Index of each pose parameter in theta and in the 5x5 information and covariance matrices.
enum PoseParam : int { kAlpha = 0, kBeta = 1, kYaw = 2, kPitch = 3, kRoll = 4 };
inline constexpr int kNumPoseParams = 5;
inline constexpr std::array<const char*, kNumPoseParams> kPoseParamNames = {"alpha", "beta", "yaw",
                                                                            "pitch", "roll"};

using PoseVector = Eigen::Matrix<double, kNumPoseParams, 1>;
using PoseMatrix = Eigen::Matrix<double, kNumPoseParams, kNumPoseParams>;

struct EulerAngles {
  double yaw = 0.0;    // about the camera y axis, radians
  double pitch = 0.0;  // about the camera x axis, radians
  double roll = 0.0;   // about the camera z axis, radians
};

struct TranslationAngles {
  double alpha = 0.0;  // angle from the camera x axis, radians, [0, pi]
  double beta = 0.0;   // azimuth in the y-z plane from +y towards +z, radians, (-pi, pi]
};

// cam1_from_cam0 with a unit translation direction.
struct RelativePose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // rotation of cam1_from_cam0
  Eigen::Vector3d t = Eigen::Vector3d::UnitZ();     // unit translation of cam1_from_cam0
};

// R = Ry(yaw) * Rx(pitch) * Rz(roll). Templated so that Ceres can differentiate it.
template <typename T>
Eigen::Matrix<T, 3, 3> RotationFromEuler(const T& yaw, const T& pitch, const T& roll) {
  using std::cos;
  using std::sin;
  const T cy = cos(yaw), sy = sin(yaw), cp = cos(pitch), sp = sin(pitch);
  const T cr = cos(roll), sr = sin(roll);
  Eigen::Matrix<T, 3, 3> R;
  R(0, 0) = cy * cr + sy * sp * sr;
  R(0, 1) = -cy * sr + sy * sp * cr;
  R(0, 2) = sy * cp;
  R(1, 0) = cp * sr;
  R(1, 1) = cp * cr;
  R(1, 2) = -sp;
  R(2, 0) = -sy * cr + cy * sp * sr;
  R(2, 1) = sy * sr + cy * sp * cr;
  R(2, 2) = cy * cp;
  return R;
}

// t(alpha, beta) as above. Templated for Ceres.
template <typename T>
Eigen::Matrix<T, 3, 1> UnitTranslationFromAngles(const T& alpha, const T& beta) {
  using std::cos;
  using std::sin;
  return Eigen::Matrix<T, 3, 1>(cos(alpha), sin(alpha) * cos(beta), sin(alpha) * sin(beta));
}

Eigen::Matrix3d RotationFromEuler(const EulerAngles& e);
// Inverse of RotationFromEuler for a proper rotation. At gimbal lock roll is set to 0.
EulerAngles EulerFromRotation(const Eigen::Matrix3d& R);

Eigen::Vector3d UnitTranslationFromAngles(const TranslationAngles& a);
// Inverse of UnitTranslationFromAngles; t need not be unit but must be non-zero.
TranslationAngles TranslationAnglesFromVector(const Eigen::Vector3d& t);

PoseVector ThetaFromPose(const RelativePose& pose);
RelativePose PoseFromTheta(const PoseVector& theta);

// Maps any (alpha, beta) to the canonical chart alpha in [0, pi], beta in (-pi, pi] that gives
// the same unit vector (an optimizer may step past alpha = 0 or pi).
TranslationAngles CanonicalTranslationAngles(double alpha, double beta);

// Wraps an angle to (-pi, pi].
double WrapAngle(double a);

// The paper's circular nearest neighbour: a + 2*k*pi with k in {-1, 0, 1}, the one closest to
// reference. For |a|, |reference| <= pi this gives |result - reference| <= pi.
double CircularNearestNeighbor(double a, double reference);

// theta_b - theta_a per parameter, with the circular parameters (beta, yaw, pitch, roll) taken
// the short way round; alpha is not circular.
PoseVector ThetaDifference(const PoseVector& theta_a, const PoseVector& theta_b);

// Angle of R_est * R_gt^T, degrees, in [0, 180].
double RotationErrorDeg(const Eigen::Matrix3d& R_est, const Eigen::Matrix3d& R_gt);
// Angle between two translation directions, degrees, in [0, 180]. NaN if either is ~zero.
double TranslationAngleErrorDeg(const Eigen::Vector3d& t_est, const Eigen::Vector3d& t_gt);

}  // namespace uafusion
