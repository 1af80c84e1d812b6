#include "uafusion/eval/label_spread_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "uafusion/eval/sigma_calibration.h"
#include "uafusion/util/statistics.h"

namespace uafusion {
namespace {

struct Problem {
  std::vector<double> errors, sigmas;
};

// Sigmas log-uniform over 1.5 decades; errors against the labels N(0, (scale sigma)^2 +
// label^2), a share `gross` of them gross failures (50 sigma) that the medians must ignore.
Problem Draw(int n, double scale, double label, uint64_t seed, double gross = 0.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Problem p;
  for (int i = 0; i < n; ++i) {
    const double sigma = 0.1 * std::pow(10.0, 1.5 * u(rng));
    const double e = scale * sigma * g(rng) + label * g(rng);
    p.sigmas.push_back(sigma);
    p.errors.push_back(u(rng) < gross ? 50.0 * sigma : e);
  }
  return p;
}

TEST(LabelSpreadFit, RecoversTheScaleAndTheLabelsSpread) {
  for (uint64_t seed : {1, 2, 3}) {
    const Problem p = Draw(3000, 2.0, 0.5, seed, 0.05);
    const SigmaScaleAndLabelSpread f = FitSigmaScaleAndLabelSpread(p.errors, p.sigmas);
    EXPECT_NEAR(f.scale, 2.0, 0.3) << "seed " << seed;
    EXPECT_NEAR(f.label_sigma, 0.5, 0.15) << "seed " << seed;
    // A scale alone absorbs the spread: wider than the truth.
    std::vector<double> z;
    for (size_t i = 0; i < p.errors.size(); ++i) z.push_back(p.errors[i] / p.sigmas[i]);
    EXPECT_GT(FitSigmaScale(z), 2.3) << "seed " << seed;
  }
}

TEST(LabelSpreadFit, ExactLabelsShowNoSpread) {
  for (uint64_t seed : {4, 5, 6}) {
    const Problem p = Draw(3000, 3.0, 0.0, seed, 0.05);
    const SigmaScaleAndLabelSpread f = FitSigmaScaleAndLabelSpread(p.errors, p.sigmas);
    EXPECT_NEAR(f.scale, 3.0, 0.3) << "seed " << seed;
    // At most a spread far below the smallest errors the scale explains (0.3 = 3 x 0.1).
    EXPECT_LT(f.label_sigma, 0.1) << "seed " << seed;
  }
}

TEST(LabelSpreadFit, TheScaleMatchesTheMedianOfAGaussian) {
  const Problem p = Draw(500, 1.5, 0.2, 7);
  std::vector<double> z;
  for (size_t i = 0; i < p.errors.size(); ++i) z.push_back(p.errors[i] / p.sigmas[i]);
  EXPECT_EQ(FitSigmaScaleBesideLabelSpread(p.errors, p.sigmas, 0.0), FitSigmaScale(z));
  const double s = FitSigmaScaleBesideLabelSpread(p.errors, p.sigmas, 0.2);
  EXPECT_NEAR(MedianZSquared(p.errors, p.sigmas, s, 0.2), kMedianChiSquare1, 0.02);
  // A spread that covers every error alone leaves the smallest scale.
  EXPECT_EQ(FitSigmaScaleBesideLabelSpread(p.errors, p.sigmas, 1e3), 1e-6);
}

TEST(LabelSpreadFit, BadInputIsRefusedOrNaN) {
  EXPECT_THROW(FitSigmaScaleAndLabelSpread({1.0}, {}), std::invalid_argument);
  EXPECT_THROW(FitSigmaScaleBesideLabelSpread({1.0}, {1.0, 2.0}, 0.1), std::invalid_argument);
  EXPECT_TRUE(std::isnan(FitSigmaScaleBesideLabelSpread({}, {}, 0.1)));
}

}  // namespace
}  // namespace uafusion
