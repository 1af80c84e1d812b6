#include "uafusion/uncertainty/planar_pose_uncertainty.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "test_util.h"
#include "uafusion/refine/planar_reprojection_cost.h"
#include "uafusion/refine/planar_two_view_ba.h"

namespace uafusion {
namespace {

struct PlanarSolved {
  SyntheticTwoView problem;
  PlanarBAResult ba;
};

PlanarSolved SolvePlanar(uint64_t seed, int n = 80) {
  SyntheticTwoViewOptions o;
  o.num_points = n;
  o.outlier_ratio = 0.0;
  o.planar_fraction = 1.0;
  o.seed = seed;
  PlanarSolved s;
  s.problem = MakeSyntheticTwoView(o);
  const SyntheticTwoView& p = s.problem;
  const auto m = PlaneFromPose(p.matches, p.camera0, p.camera1, p.cam1_from_cam0);
  s.ba = RefinePlanarTwoView(p.matches, p.camera0, p.camera1, ThetaFromPose(p.cam1_from_cam0),
                             m.value(), TwoViewBAOptions{});
  return s;
}

// ceres::Covariance of the same planar problem at the same optimum (pose, plane, 2 per point).
std::optional<PoseMatrix> CeresPlanarCovariance(const PlanarSolved& s) {
  const SyntheticTwoView& p = s.problem;
  const PoseVector& theta = s.ba.theta;
  double rot[3] = {theta[kYaw], theta[kPitch], theta[kRoll]}, tr[2] = {theta[kAlpha], theta[kBeta]};
  Eigen::Vector3d m = s.ba.plane;
  std::vector<Eigen::Vector2d> u;
  for (const Eigen::Vector3d& X : s.ba.points) u.push_back(X.hnormalized());
  ceres::Problem problem;
  for (size_t i = 0; i < u.size(); ++i)
    problem.AddResidualBlock(
        PlanarReprojectionCost::Create(p.camera0, p.camera1, p.matches.x0[i], p.matches.x1[i]),
        nullptr, rot, tr, m.data(), u[i].data());
  return testing::CeresPoseCovariance(&problem, rot, tr);
}

PoseUncertaintyOptions Unscaled() {
  PoseUncertaintyOptions o;
  o.scale_by_residual_variance = false;
  return o;
}

TEST(PlanarPoseUncertainty, EqualsCeresCovarianceOnThePlanarProblem) {
  int compared = 0;
  for (uint64_t seed = 0; seed < 15; ++seed) {
    const PlanarSolved s = SolvePlanar(seed);
    ASSERT_TRUE(s.ba.report.converged);
    const SyntheticTwoView& p = s.problem;
    const PoseUncertainty u = ComputePlanarPoseUncertainty(
        p.matches, p.camera0, p.camera1, s.ba.theta, s.ba.plane, s.ba.points, Unscaled());
    ASSERT_TRUE(u.valid);
    const auto ref = CeresPlanarCovariance(s);
    ASSERT_TRUE(ref.has_value());
    if (u.ill_conditioned) continue;
    EXPECT_LT((u.covariance - *ref).norm(), 1e-6 * ref->norm()) << "seed " << seed;
    for (int k = 0; k < kNumPoseParams; ++k)
      EXPECT_NEAR(u.inverse_variances[k] * (*ref)(k, k), 1.0, 1e-6) << "seed " << seed;
    ++compared;
  }
  EXPECT_GE(compared, 10);
}

TEST(PlanarPoseUncertainty, IsHonestOverNoiseRedraws) {
  // Monte Carlo: redraw the pixel noise of one problem, refine from the truth, and compare the
  // errors with the sigma of each solve (residual variance scaling on): NEES mean near 5.
  SyntheticTwoViewOptions o;
  o.num_points = 150;
  o.outlier_ratio = 0.0;
  o.planar_fraction = 1.0;
  o.min_depth = 2.0;  // a near plane: one well-separated minimum, no twin within the noise
  o.max_depth = 4.0;
  o.seed = 11;
  const SyntheticTwoView p = MakeSyntheticTwoView(o);
  const PoseVector truth = ThetaFromPose(p.cam1_from_cam0);
  double nees = 0.0;
  const int draws = 60;
  for (int k = 0; k < draws; ++k) {
    const Correspondences m = RedrawNoise(p, 1.0, 100 + k);
    const auto plane = PlaneFromPose(m, p.camera0, p.camera1, p.cam1_from_cam0);
    ASSERT_TRUE(plane.has_value());
    const PlanarBAResult r =
        RefinePlanarTwoView(m, p.camera0, p.camera1, truth, *plane, TwoViewBAOptions{});
    ASSERT_TRUE(r.report.converged);
    const PoseUncertainty u =
        ComputePlanarPoseUncertainty(m, p.camera0, p.camera1, r.theta, r.plane, r.points, {});
    ASSERT_TRUE(u.valid);
    const PoseVector e = ThetaDifference(truth, r.theta);
    nees += e.dot(u.information * e) / draws;
  }
  EXPECT_GT(nees, 3.0);
  EXPECT_LT(nees, 7.5);
}

TEST(PlanarPoseUncertainty, TooFewPointsIsInvalidNotNaN) {
  const PlanarSolved s = SolvePlanar(0, 30);
  const SyntheticTwoView& p = s.problem;
  const std::vector<bool> four = [&] {
    std::vector<bool> m(p.matches.size(), false);
    for (int i = 0; i < 4; ++i) m[i] = true;
    return m;
  }();
  const Correspondences few = p.matches.Select(four);
  const std::vector<Eigen::Vector3d> pts(s.ba.points.begin(), s.ba.points.begin() + 4);
  const PoseUncertainty u =
      ComputePlanarPoseUncertainty(few, p.camera0, p.camera1, s.ba.theta, s.ba.plane, pts, {});
  EXPECT_FALSE(u.valid);
  EXPECT_TRUE(u.covariance.allFinite());
}

}  // namespace
}  // namespace uafusion
