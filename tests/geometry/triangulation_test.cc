#include "uafusion/geometry/triangulation.h"

#include <gtest/gtest.h>

namespace uafusion {
namespace {

TEST(Triangulation, ExactPointsAndCheirality) {
  RelativePose pose;
  pose.R = RotationFromEuler(EulerAngles{0.1, -0.05, 0.02});
  pose.t = Eigen::Vector3d(-1, 0.1, 0.05).normalized();
  const Eigen::Vector3d X(0.4, -0.3, 6.0);
  const Eigen::Vector3d Y = pose.R * X + pose.t;
  const auto T = TriangulatePoint(pose, X.head<2>() / X.z(), Y.head<2>() / Y.z());
  ASSERT_TRUE(T.has_value());
  EXPECT_TRUE(T->X.isApprox(X, 1e-10));
  EXPECT_GT(T->parallax_deg, 1.0);
  // A point behind camera 0 is rejected.
  const Eigen::Vector3d B(0.4, -0.3, -6.0);
  const Eigen::Vector3d BY = pose.R * B + pose.t;
  EXPECT_FALSE(TriangulatePoint(pose, B.head<2>() / B.z(), BY.head<2>() / BY.z()).has_value());
}

}  // namespace
}  // namespace uafusion
