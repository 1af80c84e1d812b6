#include "uafusion/features/sift_matcher.h"

#include <gtest/gtest.h>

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

TEST(SiftMatcher, TexturelessImagesGiveNoMatches) {
  const cv::Mat flat(120, 160, CV_8UC3, cv::Scalar(128, 128, 128));
  const SiftMatchResult r = MatchSift(flat, flat, SiftMatcherOptions{});
  EXPECT_EQ(r.matches.size(), 0u);
}

}  // namespace
}  // namespace uafusion
