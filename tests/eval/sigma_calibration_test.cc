#include "uafusion/eval/sigma_calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace uafusion {
namespace {

TEST(SigmaCalibration, GaussianReferencePoints) {
  EXPECT_NEAR(NormalCoverage(1.0), 0.682689492, 1e-9);
  EXPECT_NEAR(NormalCoverage(2.0), 0.954499736, 1e-9);
  EXPECT_NEAR(NormalQuantileForCoverage(0.682689492137086), 1.0, 1e-9);
  EXPECT_NEAR(NormalQuantileForCoverage(0.95), 1.959963985, 1e-8);
  // The median of chi^2_1 is the square of the 50% two-sided quantile.
  EXPECT_NEAR(std::pow(NormalQuantileForCoverage(0.5), 2), kMedianChiSquare1, 1e-12);
  EXPECT_THROW(NormalQuantileForCoverage(1.0), std::invalid_argument);
  EXPECT_THROW(NormalQuantileForCoverage(0.0), std::invalid_argument);
}

TEST(SigmaCalibration, ReliabilityOfAKnownSample) {
  // Five z-scores: shares within the 10 levels' bounds are counted by hand.
  const std::vector<double> z = {0.0, -0.5, 1.0, 1.5, -3.0};
  const std::vector<double> levels = ReliabilityLevels();
  ASSERT_EQ(levels.size(), 10u);
  const std::vector<double> got = ObservedCoverage(z, levels);
  // Bounds: 0.126 0.253 0.385 0.524 0.674 0.842 1.036 1.282 1.645 1.960.
  const std::vector<double> want = {0.2, 0.2, 0.2, 0.4, 0.4, 0.4, 0.6, 0.6, 0.8, 0.8};
  for (size_t i = 0; i < want.size(); ++i) EXPECT_DOUBLE_EQ(got[i], want[i]) << levels[i];
  EXPECT_DOUBLE_EQ(ShareWithin(z, 1.0), 0.6);
  EXPECT_TRUE(std::isnan(ShareWithin({}, 1.0)));
}

TEST(SigmaCalibration, AGaussianSampleIsCalibratedAndAShrunkSigmaIsFound) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> z, z3;
  for (int i = 0; i < 20000; ++i) {
    const double v = g(rng);
    z.push_back(v);
    z3.push_back(3.0 * v);  // sigma reported 3x too small
  }
  EXPECT_NEAR(FitSigmaScale(z), 1.0, 0.03);
  EXPECT_NEAR(FitSigmaScale(z3), 3.0, 0.1);
  const std::vector<double> levels = ReliabilityLevels();
  const std::vector<double> got = ObservedCoverage(z, levels);
  for (size_t i = 0; i < levels.size(); ++i) EXPECT_NEAR(got[i], levels[i], 0.015);
  // Gross failures (a fifth of the sample) move the robust fit only through the median's rank:
  // it lands on the good samples' 62.5% quantile instead of their 50%, however large they are.
  for (int i = 0; i < 5000; ++i) z3.push_back(1e6);
  const double expected =
      3.0 * NormalQuantileForCoverage(0.625) / NormalQuantileForCoverage(0.5);  // 3.95
  EXPECT_NEAR(FitSigmaScale(z3), expected, 0.1);
  EXPECT_TRUE(std::isnan(FitSigmaScale({})));
  EXPECT_GT(FitSigmaScale({0.0, 0.0}), 0.0);
}

TEST(SigmaCalibration, ScalesInverseVariancesAndRoundTripsThroughJson) {
  SigmaCalibration c;
  c.geometric_scale << 1, 2, 3, 4, 5;
  c.network_scale << 0.5, 1, 1, 1, 1;
  c.fused_scale << 2, 2, 2, 2, 2;
  c.source = "pairs.txt";
  c.fit_pairs = 40;
  c.reweight = true;
  c.report = {{"within_1_sigma", 0.68}};
  PoseVector lambda;
  lambda << 100, 100, 0, 100, 100;
  const PoseVector scaled = ScaleInverseVariances(lambda, c.geometric_scale);
  EXPECT_DOUBLE_EQ(scaled[1], 25.0);  // sigma 2x larger: lambda 4x smaller
  EXPECT_EQ(scaled[2], 0.0);          // a failed parameter stays failed
  const SigmaCalibration back = SigmaCalibrationFromJson(ToJson(c));
  EXPECT_EQ(back.geometric_scale, c.geometric_scale);
  EXPECT_EQ(back.network_scale, c.network_scale);
  EXPECT_EQ(back.fused_scale, c.fused_scale);
  EXPECT_EQ(back.source, c.source);
  EXPECT_EQ(back.fit_pairs, 40);
  EXPECT_TRUE(back.reweight);
  EXPECT_EQ(back.report, c.report);
  nlohmann::json bad = ToJson(c);
  bad["fused_scale"] = {1, 1, 1};
  EXPECT_THROW(SigmaCalibrationFromJson(bad), std::invalid_argument);
  bad = ToJson(c);
  bad["network_scale"][0] = -1.0;
  EXPECT_THROW(SigmaCalibrationFromJson(bad), std::invalid_argument);
  // A file without the per-regime scale (every one before it) loads as none: network_scale
  // everywhere. One with it keeps it; a malformed or non-positive one is refused.
  EXPECT_FALSE(ToJson(c).contains("network_scale_without_geometry"));
  EXPECT_FALSE(back.network_scale_without_geometry.has_value());
  EXPECT_EQ(back.NetworkScale(false), c.network_scale);
  c.network_scale_without_geometry = PoseVector::Constant(3.0);
  const SigmaCalibration regime = SigmaCalibrationFromJson(ToJson(c));
  EXPECT_EQ(regime.NetworkScale(false), PoseVector::Constant(3.0));
  EXPECT_EQ(regime.NetworkScale(true), c.network_scale);
  bad = ToJson(c);
  bad["network_scale_without_geometry"] = {1, 1};
  EXPECT_THROW(SigmaCalibrationFromJson(bad), std::invalid_argument);
  bad["network_scale_without_geometry"] = {1, 1, 0, 1, 1};
  EXPECT_THROW(SigmaCalibrationFromJson(bad), std::invalid_argument);
}

}  // namespace
}  // namespace uafusion
