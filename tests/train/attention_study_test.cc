#include "uafusion/train/attention_study.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "torch_util.h"

namespace uafusion {
namespace {

namespace fs = std::filesystem;

TEST(AttentionStudy, CoversEverySelectedCorrespondence) {
  const fs::path dir = fs::temp_directory_path() / "uafusion_attention_study";
  fs::create_directories(dir);
  // Pairs of 10..15 correspondences, at most 12 of them fed to the network.
  const std::string cache = testing::WriteSyntheticCache(dir / "c.h5", 6);
  NetConfig config = testing::TinyNet();
  config.max_points = 12;
  torch::manual_seed(0);
  PoseNet net(config);
  std::string err;
  int64_t last = 0;
  AttentionStudyOptions options;
  const auto curves = StudyAttention(
      {net}, cache, options, [&](int64_t done, int64_t) { last = done; }, &err);
  ASSERT_TRUE(curves) << err;
  ASSERT_EQ(curves->size(), 1u);
  const AttentionDistanceCurve* all = &(*curves)[0];
  EXPECT_EQ(last, 6);
  EXPECT_EQ(all->pairs, 6);
  EXPECT_EQ(all->points, 10 + 11 + 12 + 12 + 12 + 12);
  ASSERT_EQ(all->mean_distance_px.size(), size_t(options.distance.num_percentiles));
  for (double d : all->mean_distance_px) EXPECT_TRUE(std::isfinite(d) && d >= 0);
  EXPECT_GE(all->mean_spearman, -1.0);
  EXPECT_LE(all->mean_spearman, 1.0);

  // Two models in one pass: each gets the curve it would get alone.
  torch::manual_seed(1);
  PoseNet other(config);
  const auto alone = StudyAttention({other}, cache, options, nullptr, &err);
  const auto both = StudyAttention({net, other}, cache, options, nullptr, &err);
  ASSERT_TRUE(alone && both) << err;
  ASSERT_EQ(both->size(), 2u);
  EXPECT_EQ((*both)[0].mean_distance_px, all->mean_distance_px);
  EXPECT_EQ((*both)[1].mean_distance_px, (*alone)[0].mean_distance_px);
  EXPECT_EQ((*both)[1].mean_spearman, (*alone)[0].mean_spearman);

  options.max_pairs = 2;
  const auto two = StudyAttention({net}, cache, options, nullptr, &err);
  ASSERT_TRUE(two) << err;
  EXPECT_EQ((*two)[0].points, 10 + 11);

  EXPECT_FALSE(StudyAttention({net}, (dir / "missing.h5").string(), options, nullptr, &err));
  EXPECT_NE(err.find("missing.h5"), std::string::npos) << err;
  config.point_encoder = PointEncoder::kPointNet;
  PoseNet pointnet(config);
  EXPECT_FALSE(HasAttention(config));
  EXPECT_THROW(StudyAttention({pointnet}, cache, options, nullptr, &err), std::invalid_argument);
  config.point_encoder = PointEncoder::kAttentionGnn;
  config.max_points = 8;
  EXPECT_THROW(StudyAttention({net, PoseNet(config)}, cache, options, nullptr, &err),
               std::invalid_argument);  // two configs
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uafusion
