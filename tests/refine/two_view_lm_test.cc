#include "uafusion/refine/two_view_ba.h"

#include <ceres/loss_function.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/eval/pose_metrics.h"
#include "uafusion/geometry/triangulation.h"
#include "uafusion/refine/robust_loss.h"

namespace uafusion {
namespace {

constexpr RobustLoss kLosses[] = {RobustLoss::kNone, RobustLoss::kHuber, RobustLoss::kCauchy,
                                  RobustLoss::kSoftLOne};

// A seeded problem and a start away from its optimum: the true pose moved by about 1 degree in
// every parameter, and every match (outliers included) triangulated from that pose.
struct Start {
  SyntheticTwoView problem;
  Correspondences matches;
  std::vector<Eigen::Vector3d> points;
  PoseVector theta;
};

Start PerturbedStart(uint64_t seed, double outlier_ratio) {
  SyntheticTwoViewOptions o;
  o.num_points = 300;
  o.outlier_ratio = outlier_ratio;
  o.seed = seed;
  Start s;
  s.problem = MakeSyntheticTwoView(o);
  s.theta = ThetaFromPose(s.problem.cam1_from_cam0);
  for (int k = 0; k < kNumPoseParams; ++k) s.theta[k] += ((k + seed) % 2 ? 0.015 : -0.02);
  const RelativePose start = PoseFromTheta(s.theta);
  std::vector<bool> keep(s.problem.matches.size(), false);
  for (size_t i = 0; i < keep.size(); ++i) {
    const auto X = TriangulatePoint(start, s.problem.camera0.Normalize(s.problem.matches.x0[i]),
                                    s.problem.camera1.Normalize(s.problem.matches.x1[i]));
    if (!X) continue;
    keep[i] = true;
    s.points.push_back(X->X);
  }
  s.matches = s.problem.matches.Select(keep);
  return s;
}

TwoViewBAResult Solve(const Start& s, TwoViewBAOptions o, BaSolver solver) {
  o.solver = solver;
  return RefineTwoView(s.matches, s.problem.camera0, s.problem.camera1, s.theta, s.points, o);
}

TEST(RobustLoss, EveryLossIsCeresOwn) {
  for (const RobustLoss loss : kLosses) {
    for (const double scale : {0.5, 2.0, 5.0}) {
      ceres::LossFunction* reference = nullptr;
      if (loss == RobustLoss::kHuber) reference = new ceres::HuberLoss(scale);
      if (loss == RobustLoss::kCauchy) reference = new ceres::CauchyLoss(scale);
      if (loss == RobustLoss::kSoftLOne) reference = new ceres::SoftLOneLoss(scale);
      for (const double s : {0.0, 0.1, 1.0, 3.9, 4.1, 25.0, 1e4}) {
        double rho[3] = {s, 1.0, 0.0};
        if (reference) reference->Evaluate(s, rho);
        const RobustLossTerms t = EvaluateRobustLoss(loss, scale, s);
        EXPECT_NEAR(t.rho, rho[0], 1e-12 * (1.0 + rho[0])) << ToString(loss) << " s=" << s;
        EXPECT_NEAR(t.rho1, rho[1], 1e-12) << ToString(loss) << " s=" << s;
        EXPECT_LE(rho[2], 0.0);  // why the corrector is the plain square-root weight
      }
      delete reference;
    }
  }
}

// The same optimum as Ceres' DENSE_SCHUR for every loss, on problems with outliers (where the
// robust losses differ) and from a start about a degree off.
TEST(TwoViewLm, ReachesCeresOptimumForEveryLoss) {
  for (const RobustLoss loss : kLosses) {
    for (uint64_t seed = 0; seed < 6; ++seed) {
      const Start s = PerturbedStart(seed, loss == RobustLoss::kNone ? 0.0 : 0.2);
      TwoViewBAOptions o;
      o.loss = loss;
      const TwoViewBAResult ours = Solve(s, o, BaSolver::kSchurLm);
      const TwoViewBAResult ceres = Solve(s, o, BaSolver::kCeres);
      SCOPED_TRACE(ToString(loss) + " seed " + std::to_string(seed));
      ASSERT_TRUE(ceres.report.converged) << ceres.report.message;
      ASSERT_TRUE(ours.report.converged) << ours.report.message;
      EXPECT_NEAR(ours.report.initial_cost, ceres.report.initial_cost,
                  1e-9 * ceres.report.initial_cost);
      EXPECT_NEAR(ours.report.final_cost, ceres.report.final_cost, 1e-7 * ceres.report.final_cost);
      EXPECT_LT(ours.report.final_cost, ours.report.initial_cost);
      // Huber and soft L1 grow without bound, so 20% outliers pull their optimum off the truth
      // (by about 1.5 degrees here, for both solvers); Cauchy's and the clean problem's do not.
      const RelativePose truth = s.problem.cam1_from_cam0;
      if (loss == RobustLoss::kNone || loss == RobustLoss::kCauchy) {
        EXPECT_LT(ComputePoseErrors(PoseFromTheta(ours.theta), truth).rot_deg,
                  0.5 * ComputePoseErrors(PoseFromTheta(s.theta), truth).rot_deg);
      }
      EXPECT_LT((ours.theta - ceres.theta).cwiseAbs().maxCoeff(), 1e-5);
      double point_gap = 0.0;
      for (size_t i = 0; i < ours.points.size(); ++i)
        point_gap = std::max(
            point_gap, (ours.points[i] - ceres.points[i]).norm() / (1.0 + ceres.points[i].norm()));
      EXPECT_LT(point_gap, 1e-3);
      EXPECT_LE(std::abs(ours.report.iterations - ceres.report.iterations), 2);
      EXPECT_NEAR(ours.report.final_rms_px, ceres.report.final_rms_px,
                  1e-6 * ceres.report.final_rms_px);
    }
  }
}

// Ceres started at our optimum finds nothing left to gain: the stop is a minimum, not a stall.
TEST(TwoViewLm, CeresCannotImproveOnItsOptimum) {
  for (uint64_t seed = 10; seed < 14; ++seed) {
    Start s = PerturbedStart(seed, 0.0);
    const TwoViewBAResult ours = Solve(s, TwoViewBAOptions{}, BaSolver::kSchurLm);
    ASSERT_TRUE(ours.report.converged);
    s.theta = ours.theta;
    s.points = ours.points;
    const TwoViewBAResult again = Solve(s, TwoViewBAOptions{}, BaSolver::kCeres);
    EXPECT_GE(again.report.final_cost, (1.0 - 1e-8) * ours.report.final_cost);
    EXPECT_LE(again.report.iterations, 2);
  }
}

TEST(TwoViewLm, TheIterationCapIsNoConvergenceForBothSolvers) {
  for (const BaSolver solver : {BaSolver::kSchurLm, BaSolver::kCeres}) {
    Start s = PerturbedStart(1, 0.0);
    s.theta[kYaw] += 0.2;  // far enough that one step cannot converge
    TwoViewBAOptions o;
    o.max_iterations = 1;
    const TwoViewBAResult r = Solve(s, o, solver);
    EXPECT_FALSE(r.report.converged) << ToString(solver);
    EXPECT_EQ(r.report.termination, "NO_CONVERGENCE") << ToString(solver);
    EXPECT_EQ(r.report.iterations, 1) << ToString(solver);
  }
}

// A point on camera 0's principal plane projects to infinity: a failure in the report, not a
// throw and not a NaN pose.
TEST(TwoViewLm, AResidualThatIsNotFiniteIsAFailure) {
  Start s = PerturbedStart(2, 0.0);
  s.points[0].z() = 0.0;
  const TwoViewBAResult r = Solve(s, TwoViewBAOptions{}, BaSolver::kSchurLm);
  EXPECT_FALSE(r.report.converged);
  EXPECT_EQ(r.report.termination, "FAILURE");
  EXPECT_TRUE(r.theta.allFinite());
}

TEST(TwoViewLm, SolverNamesRoundTrip) {
  for (const BaSolver b : {BaSolver::kSchurLm, BaSolver::kCeres})
    EXPECT_EQ(BaSolverFromString(ToString(b)), b);
  EXPECT_FALSE(BaSolverFromString("dense_qr").has_value());
}

}  // namespace
}  // namespace uafusion
