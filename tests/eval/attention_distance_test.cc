#include "uafusion/eval/attention_distance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "uafusion/util/random.h"

namespace uafusion {
namespace {

std::vector<Eigen::Vector4f> RandomPoints(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0, 320);
  std::vector<Eigen::Vector4f> px(n);
  for (auto& p : px) {
    p << u(rng), u(rng), 0, 0;
    p.tail<2>() = p.head<2>() + DrawLastFirst<2>([&] { return u(rng); }) * 0.05f;
  }
  return px;
}

// Row-softmax of sign * distance / scale, the diagonal included as a real softmax would be.
Eigen::MatrixXf AttentionFromDistance(const std::vector<Eigen::Vector4f>& px, float sign) {
  const int n = static_cast<int>(px.size());
  Eigen::MatrixXf a(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j)
      a(i, j) = std::exp(sign * 0.5f *
                         ((px[i].head<2>() - px[j].head<2>()).norm() +
                          (px[i].tail<2>() - px[j].tail<2>()).norm()) /
                         50.0f);
    a.row(i) /= a.row(i).sum();
  }
  return a;
}

TEST(AttentionDistance, ThreePointsByHand) {
  const std::vector<Eigen::Vector4f> px = {{0, 0, 0, 0}, {10, 0, 10, 0}, {0, 30, 0, 40}};
  const double d01 = 10, d02 = 35, d12 = (std::hypot(10, 30) + std::hypot(10, 40)) / 2;
  Eigen::MatrixXf a(3, 3);
  a << 0.0f, 0.7f, 0.3f,  // 0 attends more to 1 (near)
      0.2f, 0.0f, 0.8f,   // 1 attends more to 2 (far)
      0.1f, 0.6f, 0.3f;   // 2 attends more to 1 (farther than 0); its own weight is ignored
  AttentionDistanceAccumulator acc({/*num_percentiles=*/3});
  acc.Add(a, px);
  const AttentionDistanceCurve c = acc.Result();
  ASSERT_EQ(c.percentile.size(), 3u);
  EXPECT_DOUBLE_EQ(c.percentile[1], 50.0);
  EXPECT_EQ(c.points, 3);
  EXPECT_EQ(c.pairs, 1);
  // Least attended, per row: d02, d10, d20. Most: d01, d12, d21. The median interpolates.
  EXPECT_NEAR(c.mean_distance_px[0], (d02 + d01 + d02) / 3, 1e-4);
  EXPECT_NEAR(c.mean_distance_px[2], (d01 + d12 + d12) / 3, 1e-4);
  EXPECT_NEAR(c.mean_distance_px[1], ((d01 + d02) / 2 + (d01 + d12) / 2 + (d02 + d12) / 2) / 3,
              1e-4);
  EXPECT_NEAR(c.mean_all_px, ((d01 + d02) / 2 + (d01 + d12) / 2 + (d02 + d12) / 2) / 3, 1e-4);
  // Row 0: more attention to the nearer (-1); rows 1 and 2: to the farther (+1).
  EXPECT_NEAR(c.mean_spearman, 1.0 / 3, 1e-9);
}

TEST(AttentionDistance, AttentionToNearPointsGivesAFallingCurve) {
  AttentionDistanceAccumulator near, far;
  for (uint64_t seed = 0; seed < 4; ++seed) {
    const auto px = RandomPoints(40, seed);
    near.Add(AttentionFromDistance(px, -1), px);
    far.Add(AttentionFromDistance(px, +1), px);
  }
  const AttentionDistanceCurve cn = near.Result(), cf = far.Result();
  EXPECT_EQ(cn.points, 160);
  EXPECT_NEAR(cn.mean_spearman, -1.0, 1e-9);
  EXPECT_NEAR(cf.mean_spearman, 1.0, 1e-9);
  for (size_t p = 1; p < cn.percentile.size(); ++p) {
    EXPECT_LT(cn.mean_distance_px[p], cn.mean_distance_px[p - 1]) << p;
    EXPECT_GT(cf.mean_distance_px[p], cf.mean_distance_px[p - 1]) << p;
  }
  // The same points either way: the mean to all the others does not depend on the attention.
  EXPECT_NEAR(cn.mean_all_px, cf.mean_all_px, 1e-9);
  EXPECT_LT(cn.mean_distance_px.back(), cn.mean_all_px);
  EXPECT_GT(cn.mean_distance_px.front(), cn.mean_all_px);
}

TEST(AttentionDistance, UniformAttentionHasNoCorrelation) {
  const auto px = RandomPoints(30, 7);
  AttentionDistanceAccumulator acc;
  acc.Add(Eigen::MatrixXf::Constant(30, 30, 1.0f / 30), px);
  EXPECT_DOUBLE_EQ(acc.Result().mean_spearman, 0.0);
}

TEST(AttentionDistance, SmallOrMismatchedInput) {
  AttentionDistanceAccumulator acc;
  acc.Add(Eigen::MatrixXf::Constant(2, 2, 0.5f), RandomPoints(2, 1));
  EXPECT_EQ(acc.Result().pairs, 0);
  EXPECT_EQ(acc.Result().mean_all_px, 0.0);
  EXPECT_THROW(acc.Add(Eigen::MatrixXf::Zero(4, 3), RandomPoints(4, 1)), std::invalid_argument);
  EXPECT_THROW(AttentionDistanceAccumulator({/*num_percentiles=*/1}), std::invalid_argument);
}

}  // namespace
}  // namespace uafusion
