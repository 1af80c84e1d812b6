#include "uafusion/refine/two_view_ba.h"

#include <gtest/gtest.h>

#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/estimators/essential_ransac.h"
#include "uafusion/eval/pose_metrics.h"
#include "uafusion/geometry/triangulation.h"

namespace uafusion {
namespace {

struct RansacStart {
  SyntheticTwoView p;
  EssentialRansacResult ransac;
  Correspondences inliers;
  std::vector<Eigen::Vector3d> points;
};

RansacStart StartFromRansac(uint64_t seed) {
  SyntheticTwoViewOptions o;
  o.num_points = 400;
  o.outlier_ratio = 0.2;
  o.seed = seed;
  RansacStart s;
  s.p = MakeSyntheticTwoView(o);
  EssentialRansacOptions ro;
  ro.method = RansacMethod::kRansac;
  ro.threshold_px = 1.0;
  s.ransac = EstimateEssentialRansac(s.p.matches, s.p.camera0, s.p.camera1, ro);
  std::vector<bool> mask = s.ransac.inlier_mask;
  for (size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    const auto X = TriangulatePoint(s.ransac.pose, s.p.camera0.Normalize(s.p.matches.x0[i]),
                                    s.p.camera1.Normalize(s.p.matches.x1[i]));
    if (!X)
      mask[i] = false;
    else
      s.points.push_back(X->X);
  }
  s.inliers = s.p.matches.Select(mask);
  return s;
}

TEST(TwoViewBA, LowersReprojectionAndPoseErrorComparedWithRansac) {
  double ransac_rot = 0, ransac_trans = 0, ba_rot = 0, ba_trans = 0;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const RansacStart s = StartFromRansac(seed);
    ASSERT_TRUE(s.ransac.success);
    const auto ba = RefineTwoView(s.inliers, s.p.camera0, s.p.camera1, ThetaFromPose(s.ransac.pose),
                                  s.points, TwoViewBAOptions{});
    ASSERT_TRUE(ba.report.converged) << ba.report.message;
    EXPECT_LT(ba.report.final_cost, ba.report.initial_cost);
    EXPECT_LT(ba.report.final_rms_px, ba.report.initial_rms_px);
    EXPECT_GT(ba.report.iterations, 0);
    const PoseErrors er = ComputePoseErrors(s.ransac.pose, s.p.cam1_from_cam0);
    const PoseErrors eb = ComputePoseErrors(PoseFromTheta(ba.theta), s.p.cam1_from_cam0);
    ransac_rot += er.rot_deg;
    ransac_trans += er.trans_deg;
    ba_rot += eb.rot_deg;
    ba_trans += eb.trans_deg;
  }
  // RANSAC's tight 1 px inlier set limits what BA can gain (the pipeline re-selects for that).
  EXPECT_LT(ba_rot, 0.9 * ransac_rot);
  EXPECT_LT(ba_trans, 0.9 * ransac_trans);
}

TEST(TwoViewBA, ThetaStaysInTheCanonicalChart) {
  const RansacStart s = StartFromRansac(3);
  const auto ba = RefineTwoView(s.inliers, s.p.camera0, s.p.camera1, ThetaFromPose(s.ransac.pose),
                                s.points, TwoViewBAOptions{});
  EXPECT_GE(ba.theta[kAlpha], 0.0);
  EXPECT_LE(ba.theta[kAlpha], M_PI);
  for (int i = kBeta; i < kNumPoseParams; ++i) EXPECT_LE(std::abs(ba.theta[i]), M_PI);
}

TEST(TwoViewBA, IterationCapIsReportedAsNotConverged) {
  const RansacStart s = StartFromRansac(1);
  TwoViewBAOptions o;
  o.max_iterations = 1;
  PoseVector far = ThetaFromPose(s.ransac.pose);
  far[kYaw] += 0.2;  // far enough that one step cannot converge
  const auto ba = RefineTwoView(s.inliers, s.p.camera0, s.p.camera1, far, s.points, o);
  EXPECT_FALSE(ba.report.converged);
  EXPECT_EQ(ba.report.termination, "NO_CONVERGENCE");
}

TEST(TwoViewBA, RobustLossNamesAndBadOptions) {
  for (auto l : {RobustLoss::kNone, RobustLoss::kHuber, RobustLoss::kCauchy, RobustLoss::kSoftLOne})
    EXPECT_EQ(RobustLossFromString(ToString(l)), l);
  TwoViewBAOptions o;
  o.max_iterations = 0;
  EXPECT_THROW(o.Check(), std::invalid_argument);
  Correspondences m;
  m.Add({0, 0}, {1, 1});
  EXPECT_THROW(RefineTwoView(m, Camera{1, 1, 0, 0}, Camera{1, 1, 0, 0}, PoseVector::Zero(), {},
                             TwoViewBAOptions{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace uafusion
