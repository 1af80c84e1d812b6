#include "uafusion/estimators/essential_ransac.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/estimators/normalized_correspondences.h"
#include "uafusion/eval/pose_metrics.h"
#include "uafusion/geometry/triangulation.h"

namespace uafusion {
namespace {

TEST(EssentialRansac, RecoversPoseWithOutliersAndDifferentIntrinsics) {
  for (uint64_t seed = 0; seed < 10; ++seed) {
    SyntheticTwoViewOptions o;
    o.num_points = 300;
    o.outlier_ratio = 0.3;
    o.seed = seed;
    SyntheticTwoView p = MakeSyntheticTwoView(o);
    // Re-image view 1 with another camera: map its pixels through K1' K1^-1.
    const Camera c1{700, 690, 300, 250};
    for (auto& x : p.matches.x1) x = c1.Project(p.camera1.Normalize(x).homogeneous());
    for (auto method : {RansacMethod::kRansac, RansacMethod::kUsacMagsac}) {
      EssentialRansacOptions ro;
      ro.method = method;
      ro.threshold_px = 3.0;  // view 1's noise is now 1.4 px
      const auto r = EstimateEssentialRansac(p.matches, p.camera0, c1, ro);
      ASSERT_TRUE(r.success) << r.message;
      const PoseErrors e = ComputePoseErrors(r.pose, p.cam1_from_cam0);
      EXPECT_LT(e.rot_deg, 2.0) << "seed " << seed << " " << ToString(method);
      EXPECT_LT(e.trans_deg, 8.0) << "seed " << seed << " " << ToString(method);
      int true_pos = 0;
      for (size_t i = 0; i < r.inlier_mask.size(); ++i)
        true_pos += r.inlier_mask[i] && p.is_inlier[i];
      EXPECT_GT(true_pos, 0.6 * 0.7 * o.num_points);
      EXPECT_NEAR(r.pose.t.norm(), 1.0, 1e-12);
    }
  }
}

// A near-pure rotation whose parallax (about 0.5 px) is below the 1 px threshold but above the
// noise (0.2 px): the factorizations with the right rotation can tie on "in front or within the
// noise" although the points' depth signs agree, so that one sign of t has most of them in front
// and the other most behind. Our RANSAC breaks such a tie by the points truly in front, which are
// all the refinement's cheirality test keeps. In this family of scenes seeds 1 and 3 tie: the
// first of the order (the rule OpenCV's methods keep) kept 20% and 25% of the inliers in front,
// the tie-break 80% and 75%. (Where the counts differ by a point or two, no tie, the first rule
// still decides: seeds 17-19 keep 21-48% in front either way.)
TEST(EssentialRansac, NearPureRotationTiesGoToTheFactorizationWithPointsInFront) {
  for (uint64_t seed : {1, 3}) {
    SyntheticTwoViewOptions o;
    o.motion = SyntheticMotion::kRotationOnly;  // |t| = 0.02 of the depth unit
    o.min_depth = 15.0;                         // 750-1,250 baselines: parallax 0.4-0.7 px
    o.max_depth = 25.0;
    o.noise_px = 0.2;
    o.seed = seed;
    const SyntheticTwoView p = MakeSyntheticTwoView(o);
    EssentialRansacOptions ro;
    ro.method = RansacMethod::kLoRansac;
    const EssentialRansacResult r = EstimateEssentialRansac(p.matches, p.camera0, p.camera1, ro);
    ASSERT_TRUE(r.success) << r.message;
    EXPECT_LT(ComputePoseErrors(r.pose, p.cam1_from_cam0).rot_deg, 0.5) << "seed " << seed;
    const NormalizedCorrespondences n =
        NormalizedCorrespondences::Of(p.matches, p.camera0, p.camera1);
    int in_front = 0;
    for (size_t i = 0; i < n.size(); ++i) {
      if (!r.inlier_mask[i]) continue;
      const auto X = TriangulatePointAnyDepth(r.pose, n.x0[i].head<2>(), n.x1[i].head<2>());
      in_front += X && X->in_front;
    }
    EXPECT_GT(in_front, 0.7 * r.num_inliers) << "seed " << seed;
    // ... and the near-rotation rule decided: its mask keeps points within the noise behind.
    EXPECT_LT(in_front, r.num_inliers) << "seed " << seed;
  }
}

TEST(EssentialRansac, FewerThanFiveMatchesFails) {
  Correspondences m;
  for (int i = 0; i < 4; ++i) m.Add({10.0 * i, 5.0}, {10.0 * i + 1, 5.0});
  const Camera c{500, 500, 320, 240};
  const auto r = EstimateEssentialRansac(m, c, c, EssentialRansacOptions{});
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("fewer than 5"), std::string::npos);
}

TEST(EssentialRansac, DegenerateMatchesAreRejectedNotSolved) {
  // Every correspondence is the same point: no essential matrix is determined.
  Correspondences m;
  for (int i = 0; i < 50; ++i) m.Add({100.0, 100.0}, {120.0, 90.0});
  const Camera c{500, 500, 320, 240};
  for (const RansacMethod method : {RansacMethod::kLoRansac, RansacMethod::kUsacMagsac}) {
    EssentialRansacOptions o;
    o.method = method;
    const auto r = EstimateEssentialRansac(m, c, c, o);
    EXPECT_FALSE(r.success) << ToString(method);
    EXPECT_FALSE(r.message.empty()) << ToString(method);
  }
}

TEST(EssentialRansac, InvalidOptionsAndCamerasThrow) {
  Correspondences m;
  const Camera good{500, 500, 320, 240}, bad{0, 500, 320, 240};
  EssentialRansacOptions o;
  EXPECT_THROW(EstimateEssentialRansac(m, bad, good, o), std::invalid_argument);
  o.threshold_px = 0;
  EXPECT_THROW(EstimateEssentialRansac(m, good, good, o), std::invalid_argument);
}

TEST(EssentialRansac, MethodNamesRoundTrip) {
  for (auto m : {RansacMethod::kRansac, RansacMethod::kLmeds, RansacMethod::kUsacDefault,
                 RansacMethod::kUsacMagsac, RansacMethod::kUsacAccurate})
    EXPECT_EQ(RansacMethodFromString(ToString(m)), m);
  EXPECT_FALSE(RansacMethodFromString("nope").has_value());
}

TEST(SampsonDistance, ZeroForExactMatchesAndPixelScaled) {
  SyntheticTwoViewOptions o;
  o.num_points = 50;
  o.outlier_ratio = 0;
  o.noise_px = 0;
  const auto p = MakeSyntheticTwoView(o);
  for (double d : SampsonDistancesPx(p.matches, p.camera0, p.camera1, p.cam1_from_cam0))
    EXPECT_LT(d, 1e-9);
  // Moving one pixel by 2 px perpendicular to its epipolar line gives ~2 px / sqrt(2)... at most 2.
  Correspondences m = p.matches;
  m.x1[0].y() += 2.0;
  const double d = SampsonDistancesPx(m, p.camera0, p.camera1, p.cam1_from_cam0)[0];
  EXPECT_GT(d, 0.0);
  EXPECT_LE(d, 2.0 + 1e-9);
}

}  // namespace
}  // namespace uafusion
