#include "uafusion/uncertainty/mode_mixture.h"

#include <gtest/gtest.h>

namespace uafusion {
namespace {

PoseUncertainty Diagonal(double variance) {
  PoseUncertainty u;
  u.covariance = variance * PoseMatrix::Identity();
  u.information = PoseMatrix::Identity() / variance;
  u.inverse_variances = PoseVector::Constant(1.0 / variance);
  u.valid = true;
  return u;
}

TEST(WidenByOtherMinima, AnEquallyGoodTwinIsHalfTheMixture) {
  const PoseUncertainty best = Diagonal(1e-6);
  const PoseVector theta = PoseVector::Constant(0.3);
  PoseMinimum twin;
  twin.theta = theta;
  twin.theta[kAlpha] += 0.1;
  twin.covariance = 4e-6 * PoseMatrix::Identity();
  twin.cost = 100.0;  // the same cost as the best
  const PoseUncertainty u = WidenByOtherMinima(best, theta, 100.0, {twin}, 1.0);
  // 0.5 (1e-6) + 0.5 (4e-6 + 0.1^2) along alpha, 0.5 (1e-6 + 4e-6) elsewhere.
  EXPECT_NEAR(u.covariance(kAlpha, kAlpha), 0.5e-6 + 0.5 * (4e-6 + 0.01), 1e-12);
  EXPECT_NEAR(u.covariance(kYaw, kYaw), 2.5e-6, 1e-15);
  EXPECT_NEAR(u.inverse_variances[kAlpha], 1.0 / u.covariance(kAlpha, kAlpha), 1e-9);
  EXPECT_LT((u.information * u.covariance - PoseMatrix::Identity()).norm(), 1e-9);
  // The twin itself is now within about one sigma along alpha.
  EXPECT_LT(0.1 * 0.1 * u.inverse_variances[kAlpha], 2.0);
}

TEST(WidenByOtherMinima, AFarWorseMinimumChangesNothing) {
  const PoseUncertainty best = Diagonal(1e-6);
  PoseMinimum other;
  other.theta = PoseVector::Constant(1.0);
  other.covariance = 1e-6 * PoseMatrix::Identity();
  other.cost = 100.0 + 50.0;  // 50 sigma^2 worse: weight e^-50
  const PoseUncertainty u = WidenByOtherMinima(best, PoseVector::Zero(), 100.0, {other}, 1.0);
  EXPECT_EQ(u.covariance, best.covariance);
  EXPECT_EQ(u.inverse_variances, best.inverse_variances);
}

TEST(WidenByOtherMinima, WeightsFollowTheLikelihoodRatio) {
  PoseMinimum a, b;
  a.cost = 10.0 + 1.0;  // 1 sigma^2 (sigma^2 = 2) worse: exp(-0.5)
  b.cost = 10.0 - 3.0;  // better than the "best" is clamped to equal
  const std::vector<double> w = MinimumWeights(10.0, {a, b}, 2.0);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NEAR(w[0], std::exp(-0.5), 1e-12);
  EXPECT_NEAR(w[1], 1.0, 1e-12);
}

TEST(WidenByOtherMinima, AnInvalidUncertaintyIsPassedThrough) {
  PoseUncertainty invalid;
  PoseMinimum twin;
  const PoseUncertainty u = WidenByOtherMinima(invalid, PoseVector::Zero(), 0.0, {twin}, 1.0);
  EXPECT_FALSE(u.valid);
  EXPECT_TRUE(u.covariance.isZero());
}

}  // namespace
}  // namespace uafusion
