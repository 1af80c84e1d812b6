#include "uafusion/pipeline/image_pair_solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/eval/pose_metrics.h"

namespace uafusion {
namespace {

// A 2048 x 1536 camera pair with 1 px noise, matches imported in original pixels.
SyntheticTwoView LargeImageProblem(uint64_t seed) {
  SyntheticTwoViewOptions o;
  o.width = 2048;
  o.height = 1536;
  o.focal_px = 1600.0;
  o.num_points = 400;
  o.outlier_ratio = 0.3;
  o.noise_px = 1.0;
  o.seed = seed;
  return MakeSyntheticTwoView(o);
}

ImagePairResult Solve(const SyntheticTwoView& p, int max_side) {
  const cv::Mat blank(1536, 2048, CV_8UC3, cv::Scalar::all(0));
  ImagePairOptions o;
  o.max_side = max_side;
  o.geometric.ransac.method = RansacMethod::kLoRansac;  // deterministic for its seed
  o.geometric.ransac.threshold_px = 1.0;
  return SolveImagePair(blank, blank, p.camera0, p.camera1, o, &p.matches);
}

int Differences(const std::vector<bool>& a, const std::vector<bool>& b) {
  int n = 0;
  for (size_t i = 0; i < a.size(); ++i) n += a[i] != b[i];
  return n;
}

// For imported matches a threshold of 1 px means 1 original pixel when the solver works on images
// resized to half: the same matches select the same inliers as at full size. (Applied in the
// resized image, it would be 2 original pixels and keep many more.)
TEST(SolveImagePair, ImportedMatchesThresholdsAreInOriginalPixelsWhateverTheResize) {
  for (uint64_t seed = 0; seed < 3; ++seed) {
    const SyntheticTwoView p = LargeImageProblem(seed);
    const ImagePairResult full = Solve(p, 0);
    const ImagePairResult half = Solve(p, 1024);
    ASSERT_TRUE(full.geometric.ok()) << full.geometric.message;
    ASSERT_TRUE(half.geometric.ok()) << half.geometric.message;
    EXPECT_DOUBLE_EQ(full.threshold_scale, 1.0);
    EXPECT_NEAR(half.threshold_scale, 0.5, 1e-12);
    EXPECT_NEAR(half.geometric.ransac_report.threshold_px, 0.5, 1e-12);
    EXPECT_LE(std::abs(full.geometric.num_ransac_inliers - half.geometric.num_ransac_inliers), 1)
        << "seed " << seed;
    EXPECT_LE(Differences(full.geometric.inlier_mask, half.geometric.inlier_mask), 1)
        << "seed " << seed;
    const PoseErrors d = ComputePoseErrors(half.geometric.pose, full.geometric.pose);
    EXPECT_LT(d.rot_deg, 1e-3) << "seed " << seed;
    EXPECT_LT(d.trans_deg, 1e-2) << "seed " << seed;
  }
}

TEST(WithPixelThresholdsScaled, ScalesEveryPixelThresholdAndRejectsABadScale) {
  GeometricPoseOptions o;
  const GeometricPoseOptions s = WithPixelThresholdsScaled(o, 0.25);
  EXPECT_DOUBLE_EQ(s.ransac.threshold_px, 0.25 * o.ransac.threshold_px);
  EXPECT_DOUBLE_EQ(s.min_reselect_threshold_px, 0.25 * o.min_reselect_threshold_px);
  EXPECT_DOUBLE_EQ(s.max_reselect_threshold_px, 0.25 * o.max_reselect_threshold_px);
  EXPECT_DOUBLE_EQ(s.ba.loss_scale_px, 0.25 * o.ba.loss_scale_px);
  EXPECT_THROW(WithPixelThresholdsScaled(o, 0.0), std::invalid_argument);
  EXPECT_THROW(WithPixelThresholdsScaled(o, std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace uafusion
