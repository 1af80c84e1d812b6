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

}  // namespace
}  // namespace uafusion
