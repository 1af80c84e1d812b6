#include "uafusion/estimators/homography.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <thread>

#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/eval/pose_metrics.h"

namespace uafusion {
namespace {

SyntheticTwoView Problem(double planar_fraction, uint64_t seed, double outlier_ratio = 0.0) {
  SyntheticTwoViewOptions o;
  o.num_points = 300;
  o.outlier_ratio = outlier_ratio;
  o.noise_px = 0.5;
  o.planar_fraction = planar_fraction;
  o.seed = seed;
  return MakeSyntheticTwoView(o);
}

TEST(Homography, InlierRatioSeparatesAPlaneFromAGeneralScene) {
  for (uint64_t seed = 0; seed < 5; ++seed) {
    const SyntheticTwoView plane = Problem(1.0, seed), general = Problem(0.0, seed);
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    const std::vector<bool> all(300, true);
    // RANSAC stops early on clean data, at a minimal-sample fit whose support is below 100%.
    const double on_plane = HomographyInlierRatio(plane.matches, all, 2.0, &H);
    EXPECT_NEAR(H(2, 2), 1.0, 1e-9);  // OpenCV normalizes H(2, 2) to 1
    const double off_plane = HomographyInlierRatio(general.matches, all, 2.0, &H);
    EXPECT_GT(on_plane, 0.7) << seed;
    EXPECT_LT(off_plane, 0.5 * on_plane) << seed;
  }
}

TEST(Homography, TooFewMaskedMatchesGiveZeroAndLeaveH) {
  const SyntheticTwoView p = Problem(1.0, 3);
  std::vector<bool> mask(p.matches.size(), false);
  mask[0] = mask[1] = mask[2] = true;
  Eigen::Matrix3d H = Eigen::Matrix3d::Constant(7.0);
  EXPECT_EQ(HomographyInlierRatio(p.matches, mask, 2.0, &H), 0.0);
  EXPECT_TRUE(H.isApproxToConstant(7.0));
}

TEST(Homography, InlierMaskIsTheTransferTestOnTheMaskedMatches) {
  // A homography that shifts image 0 by (1.5, 0) px: matches displaced by that shift plus d.
  Correspondences m;
  const std::vector<double> extra = {0.0, 0.9, 1.1, 0.0, -0.99, 5.0};
  for (size_t i = 0; i < extra.size(); ++i) {
    const Eigen::Vector2d x0(10.0 * i, 20.0);
    m.Add(x0, x0 + Eigen::Vector2d(1.5 + extra[i], 0.0));
  }
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H(0, 2) = 1.5;
  H *= 3.0;  // a homography's scale must not matter
  const std::vector<bool> mask = {true, true, true, false, true, true};
  const std::vector<bool> expected = {true, true, false, false, true, false};
  EXPECT_EQ(HomographyInlierMask(m, mask, H, 1.0), expected);
}

TEST(Homography, OneDecompositionIsTheTruePose) {
  for (uint64_t seed = 0; seed < 5; ++seed) {
    const SyntheticTwoView p = Problem(1.0, seed);
    Eigen::Matrix3d H;
    ASSERT_GT(HomographyInlierRatio(p.matches, std::vector<bool>(300, true), 2.0, &H), 0.7);
    const std::vector<RelativePose> poses = HomographyDecompositions(H, p.camera0, p.camera1);
    ASSERT_FALSE(poses.empty());
    double best = 1e9;
    for (const RelativePose& pose : poses) {
      EXPECT_NEAR(pose.t.norm(), 1.0, 1e-12);
      const PoseErrors e = ComputePoseErrors(pose, p.cam1_from_cam0);
      best = std::min(best, std::max(e.rot_deg, e.trans_deg));
    }
    EXPECT_LT(best, 3.0) << "seed " << seed;
  }
}

TEST(Homography, OnAPlaneAmongOutliersTheRatioIsThePlanesShare) {
  // Random matches fall within 2 px of the plane's homography only by chance (well under 1%); the
  // plane's own transfer errors (0.5 px noise in each image) exceed 2 px in a few percent (5%
  // seen).
  for (uint64_t seed = 0; seed < 5; ++seed) {
    for (const double outliers : {0.3, 0.6}) {
      const SyntheticTwoView p = Problem(1.0, seed, outliers);
      const double on_plane =
          static_cast<double>(std::count(p.is_inlier.begin(), p.is_inlier.end(), true)) /
          p.matches.size();
      Eigen::Matrix3d H;
      const double ratio = HomographyInlierRatio(p.matches, std::vector<bool>(300, true), 2.0, &H);
      EXPECT_GT(ratio, 0.9 * on_plane) << seed << " " << outliers;
      EXPECT_LT(ratio, on_plane + 0.02) << seed << " " << outliers;
    }
  }
}

TEST(Homography, TheRatioIsAFunctionOfTheMatches) {
  // The same matches give the same homography whatever ran before, on whichever thread.
  const SyntheticTwoView p = Problem(0.4, 11, 0.3), other = Problem(0.0, 12, 0.5);
  const std::vector<bool> all(300, true);
  Eigen::Matrix3d H0, H1, H2, Hother;
  const double r0 = HomographyInlierRatio(p.matches, all, 2.0, &H0);
  HomographyInlierRatio(other.matches, all, 2.0, &Hother);
  const double r1 = HomographyInlierRatio(p.matches, all, 2.0, &H1);
  double r2 = -1.0;
  std::thread([&] { r2 = HomographyInlierRatio(p.matches, all, 2.0, &H2); }).join();
  EXPECT_GT(r0, 0.2);  // the scene's plane holds 40% of its inliers
  EXPECT_EQ(r0, r1);
  EXPECT_EQ(r0, r2);
  EXPECT_EQ(H0, H1);
  EXPECT_EQ(H0, H2);
}

}  // namespace
}  // namespace uafusion
