#include "uafusion/estimators/homography.h"

#include <gtest/gtest.h>

#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/eval/pose_metrics.h"

namespace uafusion {
namespace {

SyntheticTwoView Problem(double planar_fraction, uint64_t seed) {
  SyntheticTwoViewOptions o;
  o.num_points = 300;
  o.outlier_ratio = 0.0;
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

}  // namespace
}  // namespace uafusion
