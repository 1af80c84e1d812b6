#include "uafusion/uncertainty/pose_uncertainty.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "test_util.h"
#include "uafusion/refine/reprojection_cost.h"

namespace uafusion {
namespace {

using testing::SolveOnTrueInliers;

// The 5x5 pose covariance from ceres::Covariance on the same problem at the same optimum.
std::optional<PoseMatrix> CeresPoseCovariance(const Correspondences& m, const Camera& c0,
                                              const Camera& c1, const PoseVector& theta,
                                              std::vector<Eigen::Vector3d> pts) {
  double rot[3] = {theta[kYaw], theta[kPitch], theta[kRoll]}, tr[2] = {theta[kAlpha], theta[kBeta]};
  ceres::Problem problem;
  for (size_t i = 0; i < m.size(); ++i)
    problem.AddResidualBlock(TwoViewReprojectionCost::Create(c0, c1, m.x0[i], m.x1[i]), nullptr,
                             rot, tr, pts[i].data());
  return testing::CeresPoseCovariance(&problem, rot, tr);
}

SyntheticTwoViewOptions Clean(uint64_t seed, int n = 60) {
  SyntheticTwoViewOptions o;
  o.num_points = n;
  o.outlier_ratio = 0.0;
  o.noise_px = 1.0;
  o.seed = seed;
  return o;
}

PoseUncertaintyOptions Unscaled(PointElimination e = PointElimination::kQR) {
  PoseUncertaintyOptions o;
  o.scale_by_residual_variance = false;
  o.elimination = e;
  return o;
}

TEST(PoseUncertainty, SchurComplementEqualsCeresCovarianceOrIsFlagged) {
  int compared = 0, flagged = 0;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    const auto s = SolveOnTrueInliers(Clean(seed));
    ASSERT_TRUE(s.ba.report.converged);
    const PoseUncertainty u = ComputePoseUncertainty(
        s.inliers, s.problem.camera0, s.problem.camera1, s.ba.theta, s.ba.points, Unscaled());
    ASSERT_TRUE(u.valid);
    const auto ref = CeresPoseCovariance(s.inliers, s.problem.camera0, s.problem.camera1,
                                         s.ba.theta, s.ba.points);
    ASSERT_TRUE(ref.has_value());
    double worst = 0.0;
    for (int i = 0; i < kNumPoseParams; ++i)
      worst = std::max(worst, std::abs(u.inverse_variances[i] * (*ref)(i, i) - 1.0));
    const bool flagged_here = u.ill_conditioned || u.points_ill_conditioned;
    if (flagged_here) {
      ++flagged;
      continue;
    }
    // Not flagged: it must agree, every parameter and the full 5x5.
    EXPECT_LT(worst, 1e-6) << "seed " << seed << " full condition " << u.full_condition_estimate;
    EXPECT_LT((u.covariance - *ref).norm(), 1e-6 * ref->norm()) << "seed " << seed;
    ++compared;
  }
  EXPECT_GE(compared, 20) << flagged << " flagged";
}

TEST(PoseUncertainty, NormalEquationEliminationAgreesOnWellConditionedProblems) {
  const auto s = SolveOnTrueInliers(Clean(3));
  const auto a = ComputePoseUncertainty(s.inliers, s.problem.camera0, s.problem.camera1, s.ba.theta,
                                        s.ba.points, Unscaled());
  const auto b = ComputePoseUncertainty(s.inliers, s.problem.camera0, s.problem.camera1, s.ba.theta,
                                        s.ba.points, Unscaled(PointElimination::kNormalEquations));
  EXPECT_LT((a.information - b.information).norm(), 1e-8 * a.information.norm());
}

TEST(PoseUncertainty, IllConditionedIsFlagged) {
  // Near pure rotation: the translation direction is barely observable.
  SyntheticTwoViewOptions o = Clean(7, 80);
  o.motion = SyntheticMotion::kRotationOnly;
  o.min_depth = 200;
  o.max_depth = 400;
  const auto s = SolveOnTrueInliers(o);
  const auto u = ComputePoseUncertainty(s.inliers, s.problem.camera0, s.problem.camera1, s.ba.theta,
                                        s.ba.points, Unscaled());
  EXPECT_TRUE(u.ill_conditioned || u.rank_deficient) << "condition number " << u.condition_number;
  EXPECT_TRUE(u.inverse_variances.allFinite());
  EXPECT_TRUE(u.covariance.allFinite());
  const auto g = SolveOnTrueInliers(Clean(7, 80));
  const auto ug = ComputePoseUncertainty(g.inliers, g.problem.camera0, g.problem.camera1,
                                         g.ba.theta, g.ba.points, Unscaled());
  EXPECT_FALSE(ug.ill_conditioned) << "condition number " << ug.condition_number;
  EXPECT_LT(ug.condition_number, u.condition_number);
}

TEST(PoseUncertainty, DegenerateInputNeverGivesNaN) {
  const auto s = SolveOnTrueInliers(Clean(1, 20));
  // Every point at the same place: the pose is not observable at all.
  Correspondences m;
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 10; ++i) {
    m.Add(s.inliers.x0[0], s.inliers.x1[0]);
    pts.push_back(s.ba.points[0]);
  }
  const auto u =
      ComputePoseUncertainty(m, s.problem.camera0, s.problem.camera1, s.ba.theta, pts, Unscaled());
  EXPECT_TRUE(u.rank_deficient);
  EXPECT_TRUE(u.inverse_variances.allFinite());
  EXPECT_TRUE(u.covariance.allFinite());
  // Too few points: not valid, all zero.
  Correspondences few;
  few.Add(s.inliers.x0[0], s.inliers.x1[0]);
  const auto v = ComputePoseUncertainty(few, s.problem.camera0, s.problem.camera1, s.ba.theta,
                                        {s.ba.points[0]}, Unscaled());
  EXPECT_FALSE(v.valid);
  EXPECT_EQ(v.inverse_variances.norm(), 0.0);
}

TEST(PoseUncertainty, PredictedSigmaMatchesMonteCarloSpread) {
  // A fixed scene whose translation is well inside the (alpha, beta) chart.
  SyntheticTwoViewOptions o = Clean(0, 100);
  // ... and whose epipole is outside the image, so that no point's depth is unobservable.
  for (uint64_t seed = 0;; ++seed) {
    o.seed = seed;
    const auto p = MakeSyntheticTwoView(o);
    const Eigen::Vector3d& t = p.cam1_from_cam0.t;
    const Eigen::Vector3d e = p.camera1.K() * t;
    const bool outside = std::abs(e.z()) < 1e-9 || std::abs(e.x() / e.z() - 320) > 800 ||
                         std::abs(e.y() / e.z() - 240) > 600;
    if (std::sin(TranslationAnglesFromVector(t).alpha) > 0.6 && outside) break;
  }
  const auto base = SolveOnTrueInliers(o);
  const SyntheticTwoView& p = base.problem;
  const PoseVector truth = ThetaFromPose(p.cam1_from_cam0);
  std::vector<Eigen::Vector3d> pts;
  for (size_t i = 0; i < p.points.size(); ++i) pts.push_back(p.points[i] / p.t_metric.norm());
  const int draws = 200;
  std::vector<PoseVector> err;
  PoseVector predicted_var = PoseVector::Zero();
  for (int k = 0; k < draws; ++k) {
    const Correspondences m = RedrawNoise(p, 1.0, 1000 + k);
    const auto ba = RefineTwoView(m, p.camera0, p.camera1, truth, pts, TwoViewBAOptions{});
    ASSERT_TRUE(ba.report.converged);
    err.push_back(ThetaDifference(truth, ba.theta));
    const auto u = ComputePoseUncertainty(m, p.camera0, p.camera1, ba.theta, ba.points,
                                          PoseUncertaintyOptions{});
    predicted_var += u.covariance.diagonal() / draws;
  }
  PoseVector mean = PoseVector::Zero(), var = PoseVector::Zero();
  for (const auto& e : err) mean += e / draws;
  for (const auto& e : err) var += (e - mean).cwiseAbs2() / (draws - 1);
  for (int i = 0; i < kNumPoseParams; ++i) {
    const double ratio = std::sqrt(predicted_var[i] / var[i]);
    EXPECT_GT(ratio, 0.75) << kPoseParamNames[i];
    EXPECT_LT(ratio, 1.25) << kPoseParamNames[i];
  }
}

// The paper's translation information 1/sigma_t^2 = 1/sigma_alpha^2 + 1/sigma_beta^2 (its Fig. 4),
// averaged over seeds.
double MeanTranslationInformation(SyntheticTwoViewOptions o) {
  double sum = 0;
  const int seeds = 20;
  for (int s = 0; s < seeds; ++s) {
    o.seed = 100 + s;
    const auto sol = SolveOnTrueInliers(o);
    const auto u = ComputePoseUncertainty(sol.inliers, sol.problem.camera0, sol.problem.camera1,
                                          sol.ba.theta, sol.ba.points, Unscaled());
    sum += u.inverse_variances[kAlpha] + u.inverse_variances[kBeta];
  }
  return sum / seeds;
}

TEST(PoseUncertainty, PlanarAndSidewaysLowerTranslationInformation) {
  SyntheticTwoViewOptions general = Clean(0, 150);
  SyntheticTwoViewOptions planar = general;
  planar.planar_fraction = 1.0;
  SyntheticTwoViewOptions sideways = general;
  sideways.motion = SyntheticMotion::kSideways;
  const double g = MeanTranslationInformation(general);
  const double pl = MeanTranslationInformation(planar);
  const double sw = MeanTranslationInformation(sideways);
  EXPECT_LT(pl, 0.5 * g) << "planar " << pl << " general " << g;
  EXPECT_LT(sw, g) << "sideways " << sw << " general " << g;
}

}  // namespace
}  // namespace uafusion
