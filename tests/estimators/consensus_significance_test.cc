#include "uafusion/estimators/consensus_significance.h"

#include <gtest/gtest.h>

#include <cmath>

#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/estimators/essential_ransac.h"

namespace uafusion {
namespace {

SyntheticTwoView Problem(int num_points, double outlier_ratio, uint64_t seed,
                         double noise_px = 1.0) {
  SyntheticTwoViewOptions o;
  o.num_points = num_points;
  o.outlier_ratio = outlier_ratio;
  o.seed = seed;
  o.noise_px = noise_px;
  return MakeSyntheticTwoView(o);
}

ConsensusSignificance OfTruth(const SyntheticTwoView& p) {
  return EpipolarConsensusSignificance(p.matches, p.camera0, p.camera1, p.cam1_from_cam0);
}

TEST(ConsensusSignificance, ManyInliersOfTheTrueModelAreSignificant) {
  for (uint64_t seed = 0; seed < 5; ++seed) {
    const SyntheticTwoView p = Problem(200, 0.3, seed);
    const ConsensusSignificance s = OfTruth(p);
    EXPECT_LT(s.log10_nfa, -50.0) << "seed " << seed;
    // The minimum sits near the true inlier count (140), within a few pixels of the lines.
    EXPECT_GT(s.num_inliers, 110) << "seed " << seed;
    EXPECT_LT(s.num_inliers, 160) << "seed " << seed;
    EXPECT_LT(s.threshold_px, 5.0) << "seed " << seed;
  }
}

// 8 true inliers among 40 matches at 1 px of noise: chance gives such a consensus too (the
// expected count of 8-sets of uniform matches as close to one of their samples' models is above
// 1); 20 among 40 it does not.
TEST(ConsensusSignificance, FewInliersAmongManyMatchesAreWhatChanceGives) {
  int few_significant = 0, more_significant = 0;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    few_significant += OfTruth(Problem(40, 0.8, seed)).log10_nfa < 0.0;
    more_significant += OfTruth(Problem(40, 0.5, seed)).log10_nfa < 0.0;
  }
  EXPECT_EQ(few_significant, 0);
  EXPECT_EQ(more_significant, 10);
}

// RANSAC on matches that are all random finds a consensus: it is never significant.
TEST(ConsensusSignificance, RansacsBestModelOnRandomMatchesIsNotSignificant) {
  EssentialRansacOptions o;
  o.method = RansacMethod::kLoRansac;
  int models = 0;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const SyntheticTwoView p = Problem(30, 0.99, seed);
    const EssentialRansacResult r = EstimateEssentialRansac(p.matches, p.camera0, p.camera1, o);
    if (!r.success) continue;
    ++models;
    const ConsensusSignificance s =
        EpipolarConsensusSignificance(p.matches, p.camera0, p.camera1, r.pose);
    EXPECT_GE(s.log10_nfa, 0.0) << "seed " << seed << ": " << r.num_inliers << " inliers";
  }
  EXPECT_GE(models, 5);  // the case this test is for
}

// Exact matches are no more significant than matches a tenth of a pixel off: keypoints are not
// located better, and a floor keeps the count finite.
TEST(ConsensusSignificance, AnExactFitCountsAsATenthOfAPixel) {
  const ConsensusSignificance s = OfTruth(Problem(30, 0.0, 0, /*noise_px=*/0.0));
  EXPECT_TRUE(std::isfinite(s.log10_nfa));
  EXPECT_EQ(s.num_inliers, 30);
  EXPECT_LT(s.threshold_px, 1e-6);
  // Every distance below the floor: the same count (but for the box, moved by the noise).
  EXPECT_NEAR(OfTruth(Problem(30, 0.0, 0, 0.01)).log10_nfa, s.log10_nfa, 1e-3);
}

TEST(ConsensusSignificance, TooFewMatchesNoAreaOrNoGeometryAreNeverSignificant) {
  const SyntheticTwoView p = Problem(5, 0.0, 0);
  EXPECT_TRUE(std::isinf(OfTruth(p).log10_nfa));
  SyntheticTwoView q = Problem(50, 0.0, 0);
  const RelativePose truth = q.cam1_from_cam0;
  RelativePose no_translation = truth;  // E = 0: no epipolar line anywhere
  no_translation.t.setZero();
  EXPECT_TRUE(std::isinf(
      EpipolarConsensusSignificance(q.matches, q.camera0, q.camera1, no_translation).log10_nfa));
  for (auto& x : q.matches.x1) x.y() = 100.0;  // every point of image 1 on one row: no area
  EXPECT_TRUE(
      std::isinf(EpipolarConsensusSignificance(q.matches, q.camera0, q.camera1, truth).log10_nfa));
}

}  // namespace
}  // namespace uafusion
