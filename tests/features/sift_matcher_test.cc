#include "uafusion/features/sift_matcher.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "render_util.h"
#include "uafusion/estimators/essential_ransac.h"

namespace uafusion {
namespace {

TEST(SiftMatcher, MatchesOnARenderedPairAgreeWithTheTruePose) {
  const auto p = testing::RenderRoomPair(1, 320, 240);
  const SiftMatchResult r = MatchSift(p.view0.image, p.view1.image, SiftMatcherOptions{});
  EXPECT_GT(r.num_keypoints0, 100);
  ASSERT_GT(r.matches.size(), 50u);
  const auto d = SampsonDistancesPx(r.matches, p.camera, p.camera, p.cam1_from_cam0);
  int good = 0;
  for (double e : d) good += e < 2.0;
  EXPECT_GT(good, 0.8 * d.size());
}

// The score is the ratio test's margin, 1 - d1/d2: above 1 - ratio for every match kept, and the
// more distinctive half of the matches is the more often right one.
TEST(SiftMatcher, TheScoreIsTheRatioTestsMarginAndRanksTheRightMatchesFirst) {
  const auto p = testing::RenderRoomPair(1, 320, 240);
  const SiftMatcherOptions o;
  const SiftMatchResult r = MatchSift(p.view0.image, p.view1.image, o);
  ASSERT_GT(r.matches.size(), 50u);
  ASSERT_EQ(r.matches.score.size(), r.matches.size());
  const auto d = SampsonDistancesPx(r.matches, p.camera, p.camera, p.cam1_from_cam0);
  std::vector<size_t> order(d.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  const std::vector<double>& s = r.matches.score;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return s[a] > s[b]; });
  for (double v : s) {
    EXPECT_GT(v, 1.0 - o.ratio - 1e-9);
    EXPECT_LE(v, 1.0);
  }
  EXPECT_GT(s[order.front()] - s[order.back()], 0.1);
  const size_t half = order.size() / 2;
  int good_top = 0, good_bottom = 0;
  for (size_t k = 0; k < 2 * half; ++k) (k < half ? good_top : good_bottom) += d[order[k]] < 2.0;
  EXPECT_GE(good_top, good_bottom);
}

TEST(SiftMatcher, KeypointsAndTheMatchIndexSayTheSameAsTheMatches) {
  const auto p = testing::RenderRoomPair(1, 320, 240);
  const SiftMatchResult r = MatchSift(p.view0.image, p.view1.image, SiftMatcherOptions{});
  ASSERT_EQ(r.keypoints0.size(), static_cast<size_t>(r.num_keypoints0));
  ASSERT_EQ(r.keypoints1.size(), static_cast<size_t>(r.num_keypoints1));
  ASSERT_EQ(r.match_of0.size(), r.keypoints0.size());
  size_t k = 0;  // the matches follow the order of image 0's keypoints
  for (size_t i = 0; i < r.match_of0.size(); ++i) {
    const int j = r.match_of0[i];
    if (j < 0) continue;
    ASSERT_LT(k, r.matches.size());
    EXPECT_EQ(r.matches.x0[k], r.keypoints0[i]);
    EXPECT_EQ(r.matches.x1[k], r.keypoints1[j]);
    ++k;
  }
  EXPECT_EQ(k, r.matches.size());
}

TEST(SiftMatcher, RatioAndMutualCheckOnlyRemoveMatches) {
  const auto p = testing::RenderRoomPair(2, 240, 180);
  SiftMatcherOptions loose;
  loose.ratio = 1.0;
  loose.mutual_check = false;
  const size_t n_loose = MatchSift(p.view0.image, p.view1.image, loose).matches.size();
  const size_t n_default =
      MatchSift(p.view0.image, p.view1.image, SiftMatcherOptions{}).matches.size();
  EXPECT_LT(n_default, n_loose);
  SiftMatcherOptions bad;
  bad.ratio = 1.5;
  EXPECT_THROW(bad.Check(), std::invalid_argument);
  EXPECT_THROW(MatchSift(cv::Mat(), p.view1.image, SiftMatcherOptions{}), std::invalid_argument);
}

// RootSIFT's rows are unit vectors whose Euclidean distance is the Hellinger distance of the
// L1-normalized histograms; a row of zeros stays zeros, and only float descriptors are taken.
TEST(SiftMatcher, RootSiftRowsAreUnitAndTheirDistanceIsHellingers) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> bin(0.0f, 255.0f);
  cv::Mat d(3, 128, CV_32F);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 128; ++j) d.at<float>(i, j) = bin(rng);
  d.row(2).setTo(0.0f);
  const cv::Mat original = d.clone();
  ToRootSift(&d);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(cv::norm(d.row(i), cv::NORM_L2), 1.0, 1e-5);
  EXPECT_EQ(cv::norm(d.row(2), cv::NORM_L2), 0.0);
  const double l1a = cv::norm(original.row(0), cv::NORM_L1);
  const double l1b = cv::norm(original.row(1), cv::NORM_L1);
  double bhattacharyya = 0.0;
  for (int j = 0; j < 128; ++j)
    bhattacharyya += std::sqrt(original.at<float>(0, j) / l1a * original.at<float>(1, j) / l1b);
  EXPECT_NEAR(cv::norm(d.row(0), d.row(1), cv::NORM_L2), std::sqrt(2.0 - 2.0 * bhattacharyya),
              1e-5);
  cv::Mat doubles(1, 128, CV_64F, cv::Scalar(1.0));
  EXPECT_THROW(ToRootSift(&doubles), std::invalid_argument);
}

TEST(SiftMatcher, RootSiftMatchesOnARenderedPairAgreeWithTheTruePose) {
  const auto p = testing::RenderRoomPair(1, 320, 240);
  SiftMatcherOptions root;
  root.root_sift = true;
  const SiftMatchResult r = MatchSift(p.view0.image, p.view1.image, root);
  const SiftMatchResult plain = MatchSift(p.view0.image, p.view1.image, SiftMatcherOptions{});
  ASSERT_GT(r.matches.size(), 50u);
  EXPECT_EQ(r.num_keypoints0, plain.num_keypoints0);  // the same keypoints, other descriptors
  EXPECT_NE(r.match_of0, plain.match_of0);
  const auto d = SampsonDistancesPx(r.matches, p.camera, p.camera, p.cam1_from_cam0);
  int good = 0;
  for (double e : d) good += e < 2.0;
  EXPECT_GT(good, 0.8 * d.size());
}

TEST(SiftMatcher, TexturelessImagesGiveNoMatches) {
  const cv::Mat flat(120, 160, CV_8UC3, cv::Scalar(128, 128, 128));
  const SiftMatchResult r = MatchSift(flat, flat, SiftMatcherOptions{});
  EXPECT_EQ(r.matches.size(), 0u);
}

}  // namespace
}  // namespace uafusion
