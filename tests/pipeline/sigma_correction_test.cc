#include "uafusion/pipeline/sigma_correction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/pipeline/geometric_pose.h"

namespace uafusion {
namespace {

GeometricPoseResult Solve(uint64_t seed, const GeometricPoseOptions& o) {
  SyntheticTwoViewOptions so;
  so.num_points = 300;
  so.outlier_ratio = 0.2;
  so.seed = seed;
  const SyntheticTwoView p = MakeSyntheticTwoView(so);
  return EstimateGeometricPose(p.matches, p.camera0, p.camera1, o);
}

// z ~ N(0, exp(w . f)) with known w on random features: the fit finds w.
TEST(SigmaCorrection, FitRecoversAKnownHeteroscedasticScale) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  SigmaFeatures truth = SigmaFeatures::Zero();
  truth[0] = 1.2;   // sigma 1.8x too small overall
  truth[1] = 3.0;   // and 4.5x more on "planar" problems
  truth[4] = -0.8;  // shrinking with parallax
  std::vector<SigmaSample> samples;
  for (int i = 0; i < 20000; ++i) {
    SigmaFeatures f;
    f[0] = 1.0;
    for (int j = 1; j < kSigmaFeatures; ++j) f[j] = uniform(rng);
    f[1] = i % 5 == 0 ? 1.0 : 0.0;
    const double z = normal(rng) * std::exp(0.5 * truth.dot(f));
    samples.push_back({f, z * z});
  }
  SigmaFitOptions o;
  o.ridge = 0.0;
  o.student_nu = 0.0;  // Gaussian data, Gaussian fit
  SigmaFitReport rep;
  const SigmaFeatures w = FitSigmaWeights(samples, o, &rep);
  EXPECT_TRUE(rep.converged);
  EXPECT_LT(rep.nll_after, rep.nll_before);
  for (int j = 0; j < kSigmaFeatures; ++j) EXPECT_NEAR(w[j], truth[j], 0.1) << "feature " << j;
}

// Student-t errors (nu = 5) with a known heteroscedastic scale: the t fit finds the scale, where a
// Gaussian fit finds the variance, 5/3 of the squared scale.
TEST(SigmaCorrection, StudentFitFindsTheBodyAmongGrossErrors) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  std::chi_squared_distribution<double> chi2(5.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<SigmaSample> samples;
  for (int i = 0; i < 20000; ++i) {
    SigmaFeatures f = SigmaFeatures::Zero();
    f[0] = 1.0;
    f[3] = uniform(rng);
    const double z = normal(rng) / std::sqrt(chi2(rng) / 5.0) * std::exp(0.5 * (0.7 + 1.5 * f[3]));
    samples.push_back({f, z * z});
  }
  SigmaFitOptions o;
  o.ridge = 0.0;
  SigmaFitReport rep;
  const SigmaFeatures w = FitSigmaWeights(samples, o, &rep);
  EXPECT_TRUE(rep.converged);
  EXPECT_LT(rep.nll_after, rep.nll_before);
  EXPECT_NEAR(w[0], 0.7, 0.1);
  EXPECT_NEAR(w[3], 1.5, 0.15);
  o.student_nu = 0.0;
  const SigmaFeatures g = FitSigmaWeights(samples, o, nullptr);
  EXPECT_NEAR(g[0] - w[0], std::log(5.0 / 3.0), 0.15);
}

// sigma shrunk 3x on purpose (z^2 nine times larger) moves only the bias, by log 9.
TEST(SigmaCorrection, ShrunkSigmaIsRecoveredInTheBias) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> normal;
  std::vector<SigmaSample> samples, shrunk;
  for (int i = 0; i < 3000; ++i) {
    SigmaFeatures f;
    for (int j = 0; j < kSigmaFeatures; ++j) f[j] = j == 0 ? 1.0 : normal(rng);
    const double z = normal(rng) * std::exp(0.3 * f[5]);
    samples.push_back({f, z * z});
    shrunk.push_back({f, 9.0 * z * z});
  }
  SigmaFitOptions o;
  o.ridge = 1e-3;
  const SigmaFeatures a = FitSigmaWeights(samples, o, nullptr);
  const SigmaFeatures b = FitSigmaWeights(shrunk, o, nullptr);
  EXPECT_NEAR(std::exp(0.5 * (b[0] - a[0])), 3.0, 1e-6);
  EXPECT_TRUE((b.tail(kSigmaFeatures - 1) - a.tail(kSigmaFeatures - 1)).isZero(1e-6));
}

TEST(SigmaCorrection, EmptySamplesAndBadOptions) {
  SigmaFitReport rep;
  EXPECT_TRUE(FitSigmaWeights({}, SigmaFitOptions{}, &rep).isZero(0.0));
  EXPECT_EQ(rep.samples, 0);
  SigmaFitOptions bad;
  bad.ridge = -1.0;
  EXPECT_THROW(FitSigmaWeights({}, bad, nullptr), std::invalid_argument);
  SigmaCorrection c;
  c.weights(2, 3) = std::nan("");
  EXPECT_THROW(c.Check(), std::invalid_argument);
}

TEST(SigmaCorrection, EmptyCorrectionChangesNothing) {
  const GeometricPoseResult r = Solve(1, GeometricPoseOptions{});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.sigma_scale, PoseVector::Ones());
  EXPECT_EQ(r.sigma_correction, "");  // the result says its sigma is the first-order one
  EXPECT_EQ(SigmaCorrection().SigmaScale(r), PoseVector::Ones());
}

// A bias of log 4 on every parameter doubles sigma; the pose is untouched.
TEST(SigmaCorrection, BiasScalesEverySigmaAndKeepsThePose) {
  const GeometricPoseOptions plain;
  GeometricPoseOptions scaled;
  scaled.sigma_correction.weights.col(0).setConstant(std::log(4.0));
  scaled.sigma_correction.source = "made in code";
  const GeometricPoseResult a = Solve(2, plain), b = Solve(2, scaled);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a.theta, b.theta);
  EXPECT_EQ(b.sigma_correction, "made in code");  // its file when read from one, else its source
  scaled.sigma_correction.file = "/some/sigma.json";
  EXPECT_EQ(Solve(2, scaled).sigma_correction, "/some/sigma.json");
  for (int k = 0; k < kNumPoseParams; ++k) {
    EXPECT_NEAR(b.sigma_scale[k], 2.0, 1e-12);
    EXPECT_NEAR(b.uncertainty.inverse_variances[k], a.uncertainty.inverse_variances[k] / 4.0,
                1e-9 * a.uncertainty.inverse_variances[k]);
  }
  EXPECT_TRUE((b.uncertainty.information - a.uncertainty.information / 4.0)
                  .isZero(1e-9 * a.uncertainty.information.norm()));
  EXPECT_TRUE((b.uncertainty.covariance * b.uncertainty.information)
                  .isApprox(PoseMatrix::Identity(), 1e-6));
}

TEST(SigmaCorrection, LeavesThePlaneModelsSigmaAlone) {
  SyntheticTwoViewOptions so;
  so.num_points = 300;
  so.outlier_ratio = 0.2;
  so.planar_fraction = 1.0;
  so.seed = 8;
  const SyntheticTwoView p = MakeSyntheticTwoView(so);
  GeometricPoseOptions plain, scaled;
  scaled.sigma_correction.weights.col(0).setConstant(std::log(4.0));
  const GeometricPoseResult a = EstimateGeometricPose(p.matches, p.camera0, p.camera1, plain);
  const GeometricPoseResult b = EstimateGeometricPose(p.matches, p.camera0, p.camera1, scaled);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_TRUE(b.planar_model_taken);
  EXPECT_EQ(b.sigma_scale, PoseVector::Ones());
  EXPECT_EQ(a.uncertainty.information, b.uncertainty.information);
  // ... but not that of the free-point model on the same scene.
  scaled.planar_model = false;
  const GeometricPoseResult c = EstimateGeometricPose(p.matches, p.camera0, p.camera1, scaled);
  ASSERT_TRUE(c.ok());
  EXPECT_NEAR(c.sigma_scale[0], 2.0, 1e-12);
}

// A weight far outside the fitted range cannot scale sigma beyond the clamp.
TEST(SigmaCorrection, ScaleIsClamped) {
  const GeometricPoseResult r = Solve(3, GeometricPoseOptions{});
  ASSERT_TRUE(r.ok());
  SigmaCorrection c;
  c.weights.col(0).setConstant(1e6);
  const PoseVector s = c.SigmaScale(r);
  for (int k = 0; k < kNumPoseParams; ++k)
    EXPECT_NEAR(s[k], std::exp(0.5 * c.max_log_scale), 1e-9 * s[k]);
}

// The floor c / rho^2 widens alpha's and beta's sigma in quadrature, the rotation's not at all, and
// is negligible at a parallax of many noise angles.
TEST(SigmaCorrection, TranslationFloorWidensTheDirectionOnlyAtLowParallaxSnr) {
  SigmaCorrection c;
  c.translation_floor = 1.0;
  EXPECT_FALSE(c.empty());
  std::array<SigmaFeatures, kNumPoseParams> f;
  for (SigmaFeatures& x : f) {
    x = SigmaFeatures::Zero();
    x[0] = 1.0;
    x[kSigmaFeatures - 1] = std::log(0.01);  // a first-order sigma of 0.01 rad
  }
  const PoseVector low = c.SigmaScale(f, 1.5), high = c.SigmaScale(f, 50.0);
  const double floor_low = 1.0 / (1.5 * 1.5), floor_high = 1.0 / 2500.0;
  EXPECT_NEAR(c.TranslationFloor(1.5), floor_low, 1e-12);
  for (const int k : {kAlpha, kBeta}) {
    EXPECT_NEAR(low[k], std::sqrt(1.0 + std::pow(floor_low / 0.01, 2)), 1e-9);
    EXPECT_NEAR(high[k], std::sqrt(1.0 + std::pow(floor_high / 0.01, 2)), 1e-12);
    EXPECT_LT(high[k], 1.001);
  }
  for (const int k : {kYaw, kPitch, kRoll}) EXPECT_EQ(low[k], 1.0);
  EXPECT_EQ(c.TranslationFloor(0.0), c.max_translation_floor);                  // capped
  EXPECT_EQ(c.TranslationFloor(std::numeric_limits<double>::infinity()), 0.0);  // exact data
  c.translation_floor = -1.0;
  EXPECT_THROW(c.Check(), std::invalid_argument);
}

// Errors drawn with sigma^2 = sigma_1^2 + (c / rho^2)^2 over rho in [1, 40]: the fit finds c, and
// finds none where there is none.
TEST(SigmaCorrection, FloorFitRecoversAKnownFloor) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> log_rho(0.0, std::log(40.0));
  const auto samples = [&](double c_true) {
    std::vector<SigmaSample> out;
    for (int i = 0; i < 4000; ++i) {
      SigmaSample s;
      s.features = SigmaFeatures::Zero();
      s.features[0] = 1.0;
      const double sigma = 0.002;
      s.features[kSigmaFeatures - 1] = std::log(sigma);
      s.parallax_snr = std::exp(log_rho(rng));
      const double floor = std::min(1.0, c_true / (s.parallax_snr * s.parallax_snr));
      const double e = normal(rng) * std::sqrt(sigma * sigma + floor * floor);
      s.z2 = e * e / (sigma * sigma);
      out.push_back(s);
    }
    return out;
  };
  SigmaFitOptions o;
  o.student_nu = 0.0;
  SigmaFitReport rep;
  const double c = FitTranslationFloor(SigmaCorrection(), samples(0.3), samples(0.3), o, &rep);
  EXPECT_NEAR(c, 0.3, 0.03);
  EXPECT_LT(rep.nll_after, rep.nll_before);
  EXPECT_LT(FitTranslationFloor(SigmaCorrection(), samples(0.0), samples(0.0), o, &rep), 1e-2);
}

// A correction fitted on one RANSAC's poses says so where another runs; an empty one, one that
// does not say, and the same RANSAC say nothing.
TEST(SigmaCorrection, ARansacMismatchIsNamed) {
  SigmaCorrection c;
  c.weights(kAlpha, 0) = 0.5;
  c.file = "c.json";
  EXPECT_EQ(SigmaCorrectionRansacMismatch(c, RansacMethod::kUsacMagsac), "");  // not recorded
  c.ransac = "lo-ransac";
  EXPECT_EQ(SigmaCorrectionRansacMismatch(c, RansacMethod::kLoRansac), "");
  const std::string m = SigmaCorrectionRansacMismatch(c, RansacMethod::kUsacMagsac);
  EXPECT_NE(m.find("c.json was fitted on lo-ransac's poses"), std::string::npos) << m;
  EXPECT_NE(m.find("uafusion fit-sigma --ransac magsac, or run lo-ransac"), std::string::npos) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos);  // one line
  SigmaCorrection empty;
  empty.ransac = "lo-ransac";
  EXPECT_EQ(SigmaCorrectionRansacMismatch(empty, RansacMethod::kUsacMagsac), "");
}

// A correction's factors are ratios to the sigma it was fitted on: the other kind is named, with
// the flag that gives it.
TEST(SigmaCorrection, ASigmaMismatchIsNamed) {
  SigmaCorrection scaled;  // scale_by_residual_variance, the default
  EXPECT_EQ(SigmaCorrectionSigmaMismatch(scaled, /*unscaled=*/false), "");
  EXPECT_EQ(SigmaCorrectionSigmaMismatch(scaled, true),
            "fitted on the scaled sigma; drop --unscaled");
  SigmaCorrection plain;
  plain.scale_by_residual_variance = false;
  EXPECT_EQ(SigmaCorrectionSigmaMismatch(plain, true), "");
  EXPECT_EQ(SigmaCorrectionSigmaMismatch(plain, false),
            "fitted on the unscaled sigma; add --unscaled");
}

TEST(SigmaCorrection, FeaturesAreFiniteAndNamed) {
  const GeometricPoseResult r = Solve(4, GeometricPoseOptions{});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(SigmaFeatureNames().size(), static_cast<size_t>(kSigmaFeatures));
  for (int k = 0; k < kNumPoseParams; ++k) {
    const SigmaFeatures f = GeometricSigmaFeatures(r, k);
    EXPECT_TRUE(f.allFinite());
    EXPECT_EQ(f[0], 1.0);
    EXPECT_NEAR(f[kSigmaFeatures - 1], -0.5 * std::log(r.uncertainty.inverse_variances[k]), 1e-12);
  }
}

}  // namespace
}  // namespace uafusion
