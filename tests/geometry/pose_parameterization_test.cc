#include "uafusion/geometry/pose_parameterization.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "uafusion/util/random.h"

namespace uafusion {
namespace {

TEST(PoseParameterization, EulerAxesAndOrder) {
  // Each angle alone is a right-handed rotation about its named OpenCV camera axis.
  const double a = 0.3;
  EXPECT_TRUE(RotationFromEuler(EulerAngles{a, 0, 0})
                  .isApprox(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix()));
  EXPECT_TRUE(RotationFromEuler(EulerAngles{0, a, 0})
                  .isApprox(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix()));
  EXPECT_TRUE(RotationFromEuler(EulerAngles{0, 0, a})
                  .isApprox(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix()));
  // Order: R = Ry(yaw) Rx(pitch) Rz(roll).
  const Eigen::Matrix3d expected =
      Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix() *
      Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix() *
      Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(RotationFromEuler(EulerAngles{0.1, 0.2, 0.3}).isApprox(expected, 1e-14));
}

TEST(PoseParameterization, EulerRoundTripOverTheWholeDomain) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    const EulerAngles e{M_PI * u(rng), 0.5 * M_PI * u(rng), M_PI * u(rng)};
    const Eigen::Matrix3d R = RotationFromEuler(e);
    ASSERT_NEAR((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-14);
    const EulerAngles back = EulerFromRotation(R);
    // The rotation always round-trips; the angles do away from gimbal lock.
    ASSERT_TRUE(RotationFromEuler(back).isApprox(R, 1e-12));
    if (std::abs(std::abs(e.pitch) - M_PI_2) > 1e-3) {
      ASSERT_NEAR(WrapAngle(back.yaw - e.yaw), 0.0, 1e-9);
      ASSERT_NEAR(back.pitch, e.pitch, 1e-9);
      ASSERT_NEAR(WrapAngle(back.roll - e.roll), 0.0, 1e-9);
    }
  }
}

TEST(PoseParameterization, EulerAtGimbalLock) {
  for (double pitch : {M_PI_2, -M_PI_2, M_PI_2 - 1e-9, -M_PI_2 + 1e-9}) {
    const Eigen::Matrix3d R = RotationFromEuler(EulerAngles{0.7, pitch, -0.4});
    const EulerAngles back = EulerFromRotation(R);
    EXPECT_TRUE(RotationFromEuler(back).isApprox(R, 1e-8)) << pitch;
    EXPECT_TRUE(std::isfinite(back.yaw) && std::isfinite(back.roll));
  }
}

TEST(PoseParameterization, TranslationRoundTripIncludingPoles) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    // Half the draws crowd the singular poles alpha = 0 and pi.
    double alpha = i % 2 ? M_PI * u(rng) : (i % 4 ? 1e-7 * u(rng) : M_PI - 1e-7 * u(rng));
    const double beta = M_PI * (2 * u(rng) - 1);
    const Eigen::Vector3d t = UnitTranslationFromAngles(TranslationAngles{alpha, beta});
    ASSERT_NEAR(t.norm(), 1.0, 1e-15);
    const TranslationAngles back = TranslationAnglesFromVector(3.5 * t);
    ASSERT_GE(back.alpha, 0.0);
    ASSERT_LE(back.alpha, M_PI);
    ASSERT_GT(back.beta, -M_PI);
    ASSERT_LE(back.beta, M_PI);
    ASSERT_NEAR(back.alpha, alpha, 1e-12);
    ASSERT_NEAR((UnitTranslationFromAngles(back) - t).norm(), 0.0, 1e-14);
    if (std::sin(alpha) > 1e-6) {
      ASSERT_NEAR(WrapAngle(back.beta - beta), 0.0, 1e-8);
    }
  }
  // Exactly on a pole beta is undefined and reported as 0.
  EXPECT_EQ(TranslationAnglesFromVector({1, 0, 0}).beta, 0.0);
  EXPECT_EQ(TranslationAnglesFromVector({-1, 0, 0}).alpha, M_PI);
  // Forward motion (t along +z) is alpha = beta = pi/2.
  const TranslationAngles fwd = TranslationAnglesFromVector({0, 0, 1});
  EXPECT_NEAR(fwd.alpha, M_PI_2, 1e-15);
  EXPECT_NEAR(fwd.beta, M_PI_2, 1e-15);
}

TEST(PoseParameterization, ThetaRoundTrip) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    RelativePose p;
    p.R = RotationFromEuler(EulerAngles{M_PI * u(rng), 0.49 * M_PI * u(rng), M_PI * u(rng)});
    p.t = DrawLastFirst<3>([&] { return u(rng); }).normalized();
    const RelativePose q = PoseFromTheta(ThetaFromPose(p));
    ASSERT_TRUE(q.R.isApprox(p.R, 1e-12));
    ASSERT_TRUE(q.t.isApprox(p.t, 1e-12));
  }
}

TEST(PoseParameterization, CanonicalTranslationAnglesKeepTheVector) {
  for (double alpha : {-3.0, -0.2, 0.0, 1.0, 3.2, 6.0, 7.5})
    for (double beta : {-7.0, -3.1, 0.0, 2.0, 3.14159, 4.0}) {
      const TranslationAngles c = CanonicalTranslationAngles(alpha, beta);
      EXPECT_GE(c.alpha, 0.0);
      EXPECT_LE(c.alpha, M_PI);
      EXPECT_GT(c.beta, -M_PI);
      EXPECT_LE(c.beta, M_PI);
      EXPECT_TRUE(UnitTranslationFromAngles(c).isApprox(
          UnitTranslationFromAngles<double>(alpha, beta), 1e-12));
    }
}

TEST(PoseParameterization, WrapAndCircularNearestNeighbor) {
  EXPECT_NEAR(WrapAngle(3 * M_PI), M_PI, 1e-12);
  EXPECT_NEAR(WrapAngle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(WrapAngle(0.5), 0.5, 0.0);
  // The paper's toy case: beta_g near -pi, beta_d near +pi.
  EXPECT_NEAR(CircularNearestNeighbor(-3.0, 3.0), -3.0 + 2 * M_PI, 1e-15);
  EXPECT_NEAR(CircularNearestNeighbor(3.0, -3.0), 3.0 - 2 * M_PI, 1e-15);
  EXPECT_NEAR(CircularNearestNeighbor(0.4, 0.1), 0.4, 0.0);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int i = 0; i < 10000; ++i) {
    const double a = u(rng), r = u(rng);
    const double c = CircularNearestNeighbor(a, r);
    ASSERT_LE(std::abs(c - r), M_PI + 1e-12);
    ASSERT_NEAR(WrapAngle(c - a), 0.0, 1e-12);
  }
}

TEST(PoseParameterization, AngularErrors) {
  const Eigen::Matrix3d R = RotationFromEuler(EulerAngles{0.2, -0.1, 0.3});
  const Eigen::Matrix3d dR =
      Eigen::AngleAxisd(1e-6, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  EXPECT_NEAR(RotationErrorDeg(dR * R, R), 1e-6 * 180 / M_PI, 1e-12);
  const Eigen::Matrix3d flip =
      Eigen::AngleAxisd(M_PI - 1e-7, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_NEAR(RotationErrorDeg(flip * R, R), 180 - 1e-7 * 180 / M_PI, 1e-7);
  EXPECT_NEAR(TranslationAngleErrorDeg({1, 0, 0}, {0, 2, 0}), 90.0, 1e-12);
  EXPECT_NEAR(TranslationAngleErrorDeg({1, 0, 0}, {-1, 0, 0}), 180.0, 1e-12);
  EXPECT_TRUE(std::isnan(TranslationAngleErrorDeg({0, 0, 0}, {1, 0, 0})));
  // The short way round for circular parameters, plain difference for alpha.
  PoseVector a, b;
  a << 0.1, 3.1, -3.1, 0.0, 0.0;
  b << 0.2, -3.1, 3.1, 0.0, 0.0;
  const PoseVector d = ThetaDifference(a, b);
  EXPECT_NEAR(d[kAlpha], 0.1, 1e-15);
  EXPECT_NEAR(d[kBeta], 2 * M_PI - 6.2, 1e-12);
  EXPECT_NEAR(d[kYaw], 6.2 - 2 * M_PI, 1e-12);
}

}  // namespace
}  // namespace uafusion
