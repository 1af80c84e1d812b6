#include "uafusion/geometry/triangulation.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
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

// Matches at every depth from 2 to 10^4 baselines, noisy and noise-free, and a tenth of them near
// the epipole (where the two smallest singular values are close): the homogeneous point is the
// full SVD's (the textbook DLT) within 100 eps sigma_1 / (sigma_3 - sigma_4), the SVD's own
// resolution. Away from the epipole the fast path gives nearly every point.
TEST(Triangulation, DltNullVectorIsTheFullSvdsOnPointsAtEveryDepth) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  int general = 0, general_by_svd = 0;
  for (int i = 0; i < 4000; ++i) {
    RelativePose pose;
    pose.R = RotationFromEuler(EulerAngles{0.2 * g(rng), 0.2 * g(rng), 0.2 * g(rng)});
    pose.t = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const double depth = std::pow(10.0, 0.3 + 3.7 * std::uniform_real_distribution<double>()(rng));
    const bool near_epipole = i % 10 == 0, noise_free = i % 4 == 1;
    Eigen::Vector3d X(0.3 * g(rng), 0.3 * g(rng), 1.0);
    if (near_epipole) {  // on the baseline's line, seen from camera 0
      X = -pose.R.transpose() * pose.t + 1e-4 * Eigen::Vector3d(g(rng), g(rng), g(rng));
      if (X.z() < 0.0) X = -X;
    }
    X *= depth / X.z();
    const Eigen::Vector3d Y = pose.R * X + pose.t;
    const double noise = noise_free ? 0.0 : 1e-3;
    const Eigen::Vector2d n0 = X.hnormalized() + noise * Eigen::Vector2d(g(rng), g(rng));
    const Eigen::Vector2d n1 = Y.hnormalized() + noise * Eigen::Vector2d(g(rng), g(rng));
    const Eigen::Matrix4d A = DltMatrix(pose, n0, n1);
    bool by_svd = false;
    const Eigen::Vector4d got = DltNullVector(A, &by_svd);
    const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
    const Eigen::Vector4d ref = svd.matrixV().col(3), s = svd.singularValues();
    const double resolution = std::numeric_limits<double>::epsilon() * s[0] / (s[2] - s[3]);
    EXPECT_LT(std::min((got - ref).norm(), (got + ref).norm()), 100.0 * resolution + 1e-15)
        << i << ": depth " << depth << (noise_free ? ", noise-free" : "")
        << (near_epipole ? ", near the epipole" : "");
    if (!near_epipole) {
      ++general;
      general_by_svd += by_svd;
    }
  }
  EXPECT_LT(general_by_svd, general / 10) << "of " << general;
}

// Any 4x4 A, not only the DLT's: random matrices with a known smallest singular direction.
TEST(Triangulation, DltNullVectorOfAGeneralMatrix) {
  std::mt19937 rng(9);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix4d U =
        Eigen::Matrix4d::NullaryExpr([&] { return double(rng()) / rng.max() - 0.5; })
            .householderQr()
            .householderQ();
    const Eigen::Matrix4d V =
        Eigen::Matrix4d::NullaryExpr([&] { return double(rng()) / rng.max() - 0.5; })
            .householderQr()
            .householderQ();
    const Eigen::Vector4d s(3.0, 2.0, 1.0, i % 2 ? 1e-3 : 0.0);
    const Eigen::Vector4d got = DltNullVector(U * s.asDiagonal() * V.transpose());
    EXPECT_LT(std::min((got - V.col(3)).norm(), (got + V.col(3)).norm()), 1e-12) << i;
  }
}

TEST(Triangulation, ANonFiniteMatchGivesNoPoint) {
  const Eigen::Matrix4d A =
      DltMatrix(RelativePose{}, Eigen::Vector2d(NAN, 0.1), Eigen::Vector2d(0.2, 0.1));
  EXPECT_FALSE(DltNullVector(A).allFinite());
  RelativePose pose;
  pose.t = Eigen::Vector3d::UnitX();
  EXPECT_FALSE(TriangulatePointAnyDepth(pose, Eigen::Vector2d(NAN, 0.1), Eigen::Vector2d(0.2, 0.1))
                   .has_value());
}

}  // namespace
}  // namespace uafusion
