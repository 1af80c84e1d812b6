#include "uafusion/geometry/triangulation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <random>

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

// The DLT's A for a match (camera 0 at the origin).
Eigen::Matrix4d DltMatrix(const RelativePose& pose, const Eigen::Vector2d& n0,
                          const Eigen::Vector2d& n1) {
  Eigen::Matrix4d A;
  A.row(0) << -1.0, 0.0, n0.x(), 0.0;
  A.row(1) << 0.0, -1.0, n0.y(), 0.0;
  A.row(2) << n1.x() * pose.R.row(2) - pose.R.row(0), n1.x() * pose.t.z() - pose.t.x();
  A.row(3) << n1.y() * pose.R.row(2) - pose.R.row(1), n1.y() * pose.t.z() - pose.t.y();
  return A;
}

// Noisy matches at every depth from 2 to 10^4 baselines, a tenth of them near the epipole (where
// the two smallest singular values are close): the homogeneous point is the full SVD's (the
// textbook DLT) within what the SVD itself can resolve, 1e-12 sigma_1^2 / (sigma_3^2 - sigma_4^2)
// (the eigenvector's perturbation bound on A^T A).
TEST(Triangulation, MatchesTheFullSvdOnNoisyPointsAtEveryDepth) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  int compared = 0;
  for (int i = 0; i < 2000; ++i) {
    RelativePose pose;
    pose.R = RotationFromEuler(EulerAngles{0.2 * g(rng), 0.2 * g(rng), 0.2 * g(rng)});
    pose.t = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const double depth = std::pow(10.0, 0.3 + 3.7 * std::uniform_real_distribution<double>()(rng));
    Eigen::Vector3d X(0.3 * g(rng), 0.3 * g(rng), 1.0);
    if (i % 10 == 0) {  // on the baseline's line, seen from camera 0: near the epipole
      X = -pose.R.transpose() * pose.t + 1e-3 * Eigen::Vector3d(g(rng), g(rng), g(rng));
      if (X.z() < 0.0) X = -X;
    }
    X *= depth / X.z();
    const Eigen::Vector3d Y = pose.R * X + pose.t;
    const Eigen::Vector2d n0 = X.hnormalized() + 1e-3 * Eigen::Vector2d(g(rng), g(rng));
    const Eigen::Vector2d n1 = Y.hnormalized() + 1e-3 * Eigen::Vector2d(g(rng), g(rng));
    const auto T = TriangulatePointAnyDepth(pose, n0, n1);
    ASSERT_TRUE(T.has_value());
    if (T->X.norm() >= 1e6) continue;  // the ray beyond kFar, tested above
    const Eigen::JacobiSVD<Eigen::Matrix4d> svd(DltMatrix(pose, n0, n1), Eigen::ComputeFullV);
    Eigen::Vector4d ref = svd.matrixV().col(3);
    if (ref[3] < 0.0) ref = -ref;
    const Eigen::Vector4d got = T->X.homogeneous().normalized();
    const Eigen::Vector4d s = svd.singularValues();
    const double resolvable = 1e-12 * s[0] * s[0] / (s[2] * s[2] - s[3] * s[3]);
    EXPECT_LT((got - ref).norm(), resolvable + 1e-12) << i << ": depth " << depth;
    ++compared;
  }
  EXPECT_GT(compared, 1900);
}

}  // namespace
}  // namespace uafusion
