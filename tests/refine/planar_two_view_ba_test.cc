#include "uafusion/refine/planar_two_view_ba.h"

#include <gtest/gtest.h>

#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/eval/pose_metrics.h"

namespace uafusion {
namespace {

SyntheticTwoView PlanarProblem(uint64_t seed, double noise_px) {
  SyntheticTwoViewOptions o;
  o.num_points = 200;
  o.outlier_ratio = 0.0;
  o.noise_px = noise_px;
  o.planar_fraction = 1.0;
  o.seed = seed;
  return MakeSyntheticTwoView(o);
}

TEST(PlaneFromPose, GivesThePlaneOfTheTruePointsWithoutNoise) {
  for (uint64_t seed = 0; seed < 5; ++seed) {
    const SyntheticTwoView p = PlanarProblem(seed, 0.0);
    const auto m = PlaneFromPose(p.matches, p.camera0, p.camera1, p.cam1_from_cam0);
    ASSERT_TRUE(m.has_value());
    for (const Eigen::Vector3d& X : p.points)  // m . X = 1 at the unit-baseline scale
      EXPECT_NEAR(m->dot(X / p.t_metric.norm()), 1.0, 1e-9) << "seed " << seed;
  }
}

TEST(PlaneFromPose, RefusesWhatDoesNotDetermineAPlane) {
  const SyntheticTwoView p = PlanarProblem(0, 0.0);
  EXPECT_FALSE(PlaneFromPose(p.matches.Select(std::vector<bool>(p.matches.size(), false)),
                             p.camera0, p.camera1, p.cam1_from_cam0)
                   .has_value());
}

TEST(PlanarTwoViewBA, ConvergesToTheTruthWithoutNoiseFromAPerturbedStart) {
  const SyntheticTwoView p = PlanarProblem(3, 0.0);
  PoseVector start = ThetaFromPose(p.cam1_from_cam0);
  start += 0.02 * PoseVector::Ones();  // about a degree on every parameter
  const auto m0 = PlaneFromPose(p.matches, p.camera0, p.camera1, PoseFromTheta(start));
  ASSERT_TRUE(m0.has_value());
  const PlanarBAResult r =
      RefinePlanarTwoView(p.matches, p.camera0, p.camera1, start, *m0, TwoViewBAOptions{});
  ASSERT_TRUE(r.report.converged) << r.report.message;
  EXPECT_LT(r.report.final_cost, 1e-12);
  EXPECT_GT(r.report.initial_cost, 1.0);
  const PoseErrors e = ComputePoseErrors(PoseFromTheta(r.theta), p.cam1_from_cam0);
  EXPECT_LT(e.rot_deg, 1e-5);
  EXPECT_LT(e.trans_deg, 1e-5);
  EXPECT_EQ(r.num_behind, 0);
  ASSERT_EQ(r.points.size(), p.matches.size());
  for (const Eigen::Vector3d& X : r.points) EXPECT_NEAR(r.plane.dot(X), 1.0, 1e-9);
}

TEST(PlanarTwoViewBA, FitsNoiseWithTwoDegreesOfFreedomAPoint) {
  // At the optimum of the right model the residual variance is RSS / (4n - 2n - 8).
  double rss = 0.0, dof = 0.0;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const SyntheticTwoView p = PlanarProblem(seed, 1.0);
    const auto m0 = PlaneFromPose(p.matches, p.camera0, p.camera1, p.cam1_from_cam0);
    ASSERT_TRUE(m0.has_value());
    const PlanarBAResult r = RefinePlanarTwoView(
        p.matches, p.camera0, p.camera1, ThetaFromPose(p.cam1_from_cam0), *m0, TwoViewBAOptions{});
    ASSERT_TRUE(r.report.converged);
    rss += 2.0 * r.report.final_cost;
    dof += 2.0 * p.matches.size() - 8.0;
  }
  EXPECT_NEAR(rss / dof, 1.0, 0.1);
}

}  // namespace
}  // namespace uafusion
