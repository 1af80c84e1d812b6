#include "uafusion/estimators/lo_ransac.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <set>

#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/estimators/essential_ransac.h"
#include "uafusion/estimators/sampson_error.h"
#include "uafusion/geometry/skew.h"

namespace uafusion {
namespace {

// The angle between E and the truth's essential matrix, up to sign (0 when equal).
double EssentialDistance(const Eigen::Matrix3d& E, const RelativePose& truth) {
  Eigen::Matrix3d T = Skew(truth.t) * truth.R;
  T /= T.norm();
  const Eigen::Matrix3d e = E / E.norm();
  return std::min((e - T).norm(), (e + T).norm());
}

TEST(SampsonError, MatchesThePixelFormulaWithTheFundamentalMatrix) {
  SyntheticTwoViewOptions o;
  o.num_points = 50;
  o.seed = 3;
  const SyntheticTwoView p = MakeSyntheticTwoView(o);
  const RelativePose& pose = p.cam1_from_cam0;
  // SampsonDistancesPx forms F = K1^-T E K0^-1 in pixels; the normalized form must agree.
  const std::vector<double> reference = SampsonDistancesPx(p.matches, p.camera0, p.camera1, pose);
  const Eigen::Matrix3d E = Skew(pose.t) * pose.R;
  const SampsonScale s = SampsonScale::Of(p.camera0, p.camera1);
  for (size_t i = 0; i < p.matches.size(); ++i) {
    const Eigen::Vector3d x0 = p.camera0.Normalize(p.matches.x0[i]).homogeneous();
    const Eigen::Vector3d x1 = p.camera1.Normalize(p.matches.x1[i]).homogeneous();
    EXPECT_NEAR(std::abs(SampsonErrorPx(E, x0, x1, s)), reference[i], 1e-9 * (1.0 + reference[i]));
    const double r2 = reference[i] * reference[i];
    EXPECT_NEAR(SquaredSampsonErrorPx(E, x0, x1, s), r2, 1e-9 * (1.0 + r2));
  }
}

TEST(SampsonError, PoseJacobianMatchesFiniteDifferences) {
  const Eigen::Vector3d x0(0.1, -0.2, 1.0), x1(0.15, -0.18, 1.0);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.1, 1.0, -0.3).normalized()).toRotationMatrix();
  const Eigen::Vector3d t = Eigen::Vector3d(0.3, 0.1, 0.9).normalized();
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = t.cross(Eigen::Vector3d::UnitX()).normalized();
  B.col(1) = t.cross(B.col(0));
  const SampsonScale s{1.0 / (500.0 * 500.0), 1.0 / (510.0 * 510.0), 1.0 / (700.0 * 700.0),
                       1.0 / (690.0 * 690.0)};
  Eigen::Matrix<double, 1, 5> J;
  const double r = SampsonErrorPx(R, t, B, Skew(t) * R, x0, x1, s, &J);
  EXPECT_DOUBLE_EQ(r, SampsonErrorPx(Skew(t) * R, x0, x1, s));
  // The error at the pose moved by h along parameter k: exp([omega]x) R, normalize(t + B delta).
  auto moved = [&](int k, double h) {
    Eigen::Matrix<double, 5, 1> d = Eigen::Matrix<double, 5, 1>::Zero();
    d[k] = h;
    const Eigen::Vector3d omega = d.head<3>();
    const Eigen::Matrix3d R_new =
        (omega.norm() > 0 ? Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix()
                          : Eigen::Matrix3d::Identity()) *
        R;
    const Eigen::Vector3d t_new = (t + B * d.tail<2>()).normalized();
    return SampsonErrorPx(Skew(t_new) * R_new, x0, x1, s);
  };
  const double h = 1e-6;
  for (int k = 0; k < 5; ++k) {
    const double fd = (moved(k, h) - moved(k, -h)) / (2 * h);
    EXPECT_NEAR(J[k], fd, 1e-6 * (1.0 + std::abs(fd))) << "parameter " << k;
    EXPECT_GT(std::abs(J[k]), 1e-3) << "parameter " << k;  // a zero column would pass vacuously
  }
}

TEST(RansacStoppingRule, TheStandardFormula) {
  // log(0.01) / log(1 - 0.5^5) = 145.07...
  EXPECT_EQ(RansacIterationsNeeded(0.5, 5, 0.99, 100000), 146);
  EXPECT_EQ(RansacIterationsNeeded(1.0, 5, 0.99, 100000), 1);
  EXPECT_EQ(RansacIterationsNeeded(0.0, 5, 0.99, 777), 777);
  EXPECT_EQ(RansacIterationsNeeded(1e-4, 5, 0.9999, 5000), 5000);  // 0.0001^5: cap
  // More confidence or fewer inliers never need fewer samples.
  EXPECT_GE(RansacIterationsNeeded(0.5, 5, 0.9999, 100000),
            RansacIterationsNeeded(0.5, 5, 0.99, 100000));
  EXPECT_GE(RansacIterationsNeeded(0.3, 5, 0.99, 100000),
            RansacIterationsNeeded(0.5, 5, 0.99, 100000));
}

TEST(ProsacSampler, DrawsDistinctIndicesFromAGrowingPrefix) {
  ProsacSampler sampler(200, 5, 10000, 1);
  std::vector<int> sample;
  int last_prefix = 5;
  for (int k = 0; k < 3000; ++k) {
    sampler.Draw(&sample);
    ASSERT_EQ(sample.size(), 5u);
    EXPECT_EQ(std::set<int>(sample.begin(), sample.end()).size(), 5u);
    for (int i : sample) EXPECT_LT(i, sampler.prefix());
    EXPECT_GE(sampler.prefix(), last_prefix);
    last_prefix = sampler.prefix();
  }
  EXPECT_GT(last_prefix, 5);
  ProsacSampler uniform(200, 5, 10000, 1, /*progressive=*/false);
  EXPECT_EQ(uniform.prefix(), 200);
}

SyntheticTwoView Problem(uint64_t seed, double outliers, int n = 300, double noise = 0.5) {
  SyntheticTwoViewOptions o;
  o.num_points = n;
  o.outlier_ratio = outliers;
  o.noise_px = noise;
  o.seed = seed;
  return MakeSyntheticTwoView(o);
}

TEST(LoRansac, RecoversThePoseWithHalfOutliers) {
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const SyntheticTwoView p = Problem(seed, 0.5);
    LoRansacOptions o;
    o.seed = seed;
    const LoRansacResult r = EstimateEssentialLoRansac(p.matches, p.camera0, p.camera1, o);
    ASSERT_TRUE(r.success);
    EXPECT_LT(EssentialDistance(r.E, p.cam1_from_cam0), 0.05) << "seed " << seed;
    // Most true inliers are kept and few outliers taken.
    int kept = 0, wrong = 0, inliers = 0;
    for (size_t i = 0; i < p.matches.size(); ++i) {
      inliers += p.is_inlier[i];
      kept += p.is_inlier[i] && r.inlier_mask[i];
      wrong += !p.is_inlier[i] && r.inlier_mask[i];
    }
    EXPECT_GT(kept, 0.8 * inliers);
    EXPECT_LT(wrong, 0.05 * inliers);
    EXPECT_EQ(r.report.num_inliers, kept + wrong);
    EXPECT_GE(r.report.iterations, o.min_iterations);
    EXPECT_LT(r.report.iterations, o.max_iterations);  // the stopping rule ended it
  }
}

TEST(LoRansac, DeterministicForASeed) {
  const SyntheticTwoView p = Problem(5, 0.6);
  LoRansacOptions o;
  o.seed = 11;
  const LoRansacResult a = EstimateEssentialLoRansac(p.matches, p.camera0, p.camera1, o);
  const LoRansacResult b = EstimateEssentialLoRansac(p.matches, p.camera0, p.camera1, o);
  EXPECT_EQ(a.E, b.E);
  EXPECT_EQ(a.inlier_mask, b.inlier_mask);
  EXPECT_EQ(a.report.iterations, b.report.iterations);
}

TEST(LoRansac, LocalOptimizationLowersTheCost) {
  // Against the same run without it, the local optimization never ends at a higher MSAC cost.
  double with = 0, without = 0;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const SyntheticTwoView p = Problem(100 + seed, 0.3, 300, 1.0);
    LoRansacOptions o;
    o.seed = seed;
    with += EstimateEssentialLoRansac(p.matches, p.camera0, p.camera1, o).report.cost;
    o.lo_rounds = 0;
    without += EstimateEssentialLoRansac(p.matches, p.camera0, p.camera1, o).report.cost;
  }
  EXPECT_LT(with, without);
}

TEST(LoRansac, WideningAndOptimizingAgainstTheMinimalBestReachLowerMinima) {
  // A narrow field of view (31 degrees) with few inliers among many outliers, as DTU's real
  // pairs: the rotation trades against the translation along a shallow valley, and the old rule
  // (optimize only a sample's model that beats the refined best, from 2x the threshold in 3
  // rounds; the rest as today) settles in a local minimum of the MSAC cost where the defaults
  // reach a lower one. Not on every problem (the random paths differ, and some end a little
  // higher), but in sum, and the pose is closer to the truth.
  LoRansacOptions old_rule;
  old_rule.optimize_against_minimal = false;
  old_rule.lo_threshold_factor = 2.0;
  old_rule.lo_rounds = 3;
  double cost_new = 0, cost_old = 0, err_new = 0, err_old = 0;
  int higher = 0;
  const int problems = 30;
  for (uint64_t seed = 0; seed < problems; ++seed) {
    SyntheticTwoViewOptions g;
    g.num_points = 90;
    g.outlier_ratio = 0.65;
    g.noise_px = 0.5;
    g.focal_px = 1150.0;  // 640 px wide: 31 degrees
    g.seed = 300 + seed;
    const SyntheticTwoView p = MakeSyntheticTwoView(g);
    LoRansacOptions o;
    o.seed = seed;
    old_rule.seed = seed;
    const LoRansacResult a = EstimateEssentialLoRansac(p.matches, p.camera0, p.camera1, o);
    const LoRansacResult b = EstimateEssentialLoRansac(p.matches, p.camera0, p.camera1, old_rule);
    ASSERT_TRUE(a.success && b.success) << "seed " << seed;
    cost_new += a.report.cost;
    cost_old += b.report.cost;
    higher += a.report.cost > b.report.cost + 1e-9;
    err_new += EssentialDistance(a.E, p.cam1_from_cam0);
    err_old += EssentialDistance(b.E, p.cam1_from_cam0);
  }
  std::printf("MSAC cost sum new %.2f old %.2f; higher in %d of %d; E distance sum %.4f %.4f\n",
              cost_new, cost_old, higher, problems, err_new, err_old);
  EXPECT_LT(cost_new, cost_old);
  EXPECT_LT(err_new, 0.95 * err_old);
}

TEST(LoRansac, ProsacFindsTheModelWithinAFewSamplesWhenScoresRankTheInliers) {
  // 80% outliers: a uniform sample is all inliers with probability 0.2^5 = 0.03%, so 60 samples
  // rarely contain one. The matcher's score ranks the inliers first, and PROSAC draws from them.
  int prosac_found = 0, uniform_found = 0;
  for (uint64_t seed = 0; seed < 5; ++seed) {
    SyntheticTwoView p = Problem(200 + seed, 0.8, 500);
    for (size_t i = 0; i < p.matches.size(); ++i)
      p.matches.score[i] = p.is_inlier[i] ? 1.0 + 0.001 * i : 0.5;
    LoRansacOptions o;
    o.seed = seed;
    o.min_iterations = o.max_iterations = 60;
    const LoRansacResult a = EstimateEssentialLoRansac(p.matches, p.camera0, p.camera1, o);
    EXPECT_TRUE(a.report.prosac);
    prosac_found += a.success && a.report.num_inliers >= 80;  // of the 100 inliers
    o.prosac = false;
    const LoRansacResult b = EstimateEssentialLoRansac(p.matches, p.camera0, p.camera1, o);
    EXPECT_FALSE(b.report.prosac);
    uniform_found += b.success && b.report.num_inliers >= 80;
  }
  EXPECT_EQ(prosac_found, 5);
  EXPECT_LE(uniform_found, 2);
}

TEST(LoRansac, TooFewMatchesFail) {
  const SyntheticTwoView p = Problem(1, 0.0, 4);
  const LoRansacResult r = EstimateEssentialLoRansac(p.matches, p.camera0, p.camera1, {});
  EXPECT_FALSE(r.success);
  LoRansacOptions bad;
  bad.min_iterations = 0;
  EXPECT_THROW(bad.Check(), std::invalid_argument);
}

TEST(EssentialRansac, OwnLoRansacFindsThePoseAndTheInliers) {
  // Through EstimateEssentialRansac: recoverPose's cheirality on our model and mask. The pipeline
  // refines the pose by BA afterwards (pipeline/geometric_pose.h), so what this stage must give
  // is a pose near the truth and the inliers.
  for (uint64_t seed = 0; seed < 5; ++seed) {
    const SyntheticTwoView p = Problem(300 + seed, 0.3, 400, 1.0);
    EssentialRansacOptions ours;
    ours.method = RansacMethod::kLoRansac;
    const EssentialRansacResult a = EstimateEssentialRansac(p.matches, p.camera0, p.camera1, ours);
    ASSERT_TRUE(a.success);
    ASSERT_TRUE(a.report.lo_ransac.has_value());
    EXPECT_GE(a.report.lo_ransac->iterations, ours.min_iterations);
    EXPECT_EQ(a.report.method, RansacMethod::kLoRansac);
    const double angle =
        Eigen::AngleAxisd(a.pose.R * p.cam1_from_cam0.R.transpose()).angle() * 180.0 / M_PI;
    EXPECT_LT(angle, 2.0);
    EXPECT_GT(a.pose.t.dot(p.cam1_from_cam0.t), std::cos(5.0 * M_PI / 180.0));
    int true_inliers = 0;
    for (size_t i = 0; i < p.matches.size(); ++i) true_inliers += p.is_inlier[i];
    EXPECT_GT(a.num_inliers, 0.6 * true_inliers);  // 1 px at 1 px noise keeps about 68%
  }
}

}  // namespace
}  // namespace uafusion
