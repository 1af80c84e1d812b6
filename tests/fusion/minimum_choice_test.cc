#include "uafusion/fusion/minimum_choice.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace uafusion {
namespace {

// Two twins that fit alike (weights 0.5), 0.4 rad apart in alpha and 0.1 rad in yaw, each with
// sigma 0.01 rad.
std::vector<WeightedMinimum> Twins(double weight_reported = 0.5) {
  WeightedMinimum a, b;
  a.theta << 1.0, 0.2, 0.0, 0.0, 0.0;
  b.theta << 1.4, 0.2, 0.1, 0.0, 0.0;
  a.covariance = b.covariance = PoseMatrix::Identity() * 1e-4;
  a.weight = a.selection_weight = weight_reported;
  b.weight = b.selection_weight = 1.0 - weight_reported;
  return {a, b};
}

PoseVector Lambda(double sigma) { return PoseVector::Constant(1.0 / (sigma * sigma)); }

TEST(ChooseGeometricMinimum, ANetworkNearTheTwinChoosesIt) {
  PoseVector theta_d;
  theta_d << 1.35, 0.25, 0.08, 0.02, -0.01;  // nearer the twin, by a sure network
  const MinimumChoice c = ChooseGeometricMinimum(Twins(), theta_d, Lambda(0.1));
  EXPECT_EQ(c.index, 1u);
  EXPECT_GT(c.posterior[1], 0.9);
  EXPECT_NEAR(c.posterior[0] + c.posterior[1], 1.0, 1e-12);
  // Geometry's sigma about the twin is the mixture's under geometry's weights, not the network's:
  // 0.5 * 0.4^2 + 1e-4 in alpha, as about the reported pose.
  const PoseVector lambda_g = InverseVariancesAbout(Twins(), c.index);
  EXPECT_NEAR(1.0 / lambda_g[0], 0.5 * 0.16 + 1e-4, 1e-12);
  EXPECT_NEAR(1.0 / lambda_g[2], 0.5 * 0.01 + 1e-4, 1e-12);
  EXPECT_NEAR(1.0 / lambda_g[1], 1e-4, 1e-12);
}

TEST(ChooseGeometricMinimum, ANetworkThatCannotTellThemApartKeepsGeometrysChoice) {
  PoseVector theta_d;
  theta_d << 1.35, 0.25, 0.08, 0.02, -0.01;  // nearer the twin, but sigma 3 rad
  const MinimumChoice c = ChooseGeometricMinimum(Twins(0.6), theta_d, Lambda(3.0));
  EXPECT_EQ(c.index, 0u);
  EXPECT_NEAR(c.posterior[0], 0.6, 0.01);  // close to geometry's own weights
}

TEST(ChooseGeometricMinimum, ThePointsOffThePlaneMustBeOutweighed) {
  PoseVector theta_d;
  theta_d << 1.3, 0.2, 0.07, 0.0, 0.0;  // nearer the twin, with sigma 0.2 rad
  std::vector<WeightedMinimum> m = Twins();
  EXPECT_EQ(ChooseGeometricMinimum(m, theta_d, Lambda(0.2)).index, 1u);
  m[0].selection_weight = 0.99;  // the points off the plane chose the reported one
  m[1].selection_weight = 0.01;
  const MinimumChoice c = ChooseGeometricMinimum(m, theta_d, Lambda(0.2));
  EXPECT_EQ(c.index, 0u);
  // The sigma still spans the twin: it follows the plane's weights, not the selection's.
  EXPECT_NEAR(1.0 / InverseVariancesAbout(m, c.index)[0], 0.5 * 0.16 + 1e-4, 1e-12);
  // A sure network outweighs them.
  EXPECT_EQ(ChooseGeometricMinimum(m, theta_d, Lambda(0.02)).index, 1u);
}

TEST(ChooseGeometricMinimum, AnglesAreComparedTheShortWayRound) {
  std::vector<WeightedMinimum> m = Twins();
  m[0].theta[2] = M_PI - 0.01;  // yaw just below pi
  m[1].theta = m[0].theta;
  m[1].theta[2] = 0.5;  // the twin far from it
  PoseVector theta_d = m[0].theta;
  theta_d[2] = -M_PI + 0.01;   // the network just above -pi: 0.02 rad from the reported pose
  theta_d[0] = m[1].theta[0];  // and alpha at the twin's, which must not outweigh yaw
  const MinimumChoice c = ChooseGeometricMinimum(m, theta_d, Lambda(0.2));
  EXPECT_EQ(c.index, 0u);
}

TEST(ChooseGeometricMinimum, OneMinimumIsItselfAndBadInputThrows) {
  const std::vector<WeightedMinimum> one = {Twins()[0]};
  std::vector<WeightedMinimum> m = one;
  m[0].weight = m[0].selection_weight = 1.0;
  const MinimumChoice c = ChooseGeometricMinimum(m, PoseVector::Zero(), Lambda(0.1));
  EXPECT_EQ(c.index, 0u);
  EXPECT_DOUBLE_EQ(c.posterior[0], 1.0);
  EXPECT_NEAR(1.0 / InverseVariancesAbout(m, 0)[0], 1e-4, 1e-15);
  EXPECT_THROW(ChooseGeometricMinimum({}, PoseVector::Zero(), Lambda(0.1)), std::invalid_argument);
  EXPECT_THROW(ChooseGeometricMinimum(m, PoseVector::Zero(), PoseVector::Zero()),
               std::invalid_argument);
}

TEST(WidenFusedByMixture, TheOtherMinimaComeBackIntoTheFusedSigma) {
  const std::vector<WeightedMinimum> m = Twins(0.5);
  PoseVector theta_f = m[0].theta;
  theta_f[0] += 0.02;  // the fusion moved alpha a little off the reported minimum
  const PoseVector lambda_f = Lambda(0.005);
  const PoseVector widened = WidenFusedByMixture(m, 0, theta_f, lambda_f);
  // alpha: 0.5 (0.005^2 + 0.02^2) + 0.5 (1e-4 + 0.38^2); the twin is 0.38 rad from theta_f.
  EXPECT_NEAR(1.0 / widened[0], 0.5 * (2.5e-5 + 4e-4) + 0.5 * (1e-4 + 0.38 * 0.38), 1e-12);
  // beta, where the twins agree: the fused variance and the twin's own, weighed by geometry.
  EXPECT_NEAR(1.0 / widened[1], 0.5 * 2.5e-5 + 0.5 * 1e-4, 1e-15);
  // yaw, where they disagree by 0.1 rad: the twin's spread is kept, only the reported minimum's
  // own part narrows to the fused one.
  EXPECT_NEAR(1.0 / widened[2], 0.5 * 2.5e-5 + 0.5 * (1e-4 + 0.01), 1e-12);
}

TEST(WidenFusedByMixture, ASureGeometryKeepsTheFusedSigma) {
  std::vector<WeightedMinimum> m = Twins();
  m[0].weight = 1.0;  // the twin has no weight
  m[1].weight = 0.0;
  const PoseVector lambda_f = Lambda(0.003);
  const PoseVector widened = WidenFusedByMixture(m, 0, m[0].theta, lambda_f);
  for (int p = 0; p < kNumPoseParams; ++p) EXPECT_NEAR(widened[p] / lambda_f[p], 1.0, 1e-12);
  PoseVector none = lambda_f;
  none[3] = 0.0;  // no information stays none
  EXPECT_EQ(WidenFusedByMixture(m, 0, m[0].theta, none)[3], 0.0);
  EXPECT_THROW(WidenFusedByMixture(m, 2, m[0].theta, lambda_f), std::invalid_argument);
}

}  // namespace
}  // namespace uafusion
