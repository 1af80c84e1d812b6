#include "uafusion/train/inference.h"

#include <gtest/gtest.h>

#include <cmath>

#include "torch_util.h"

namespace uafusion {
namespace {

// Geometry's two minima in `pair`, alike (weights 0.5, sigma 0.01 rad): at `theta` with yaw moved
// by `yaw_reported` (the reported one, theta_g, under the mixture's sigma) and by `yaw_twin`.
std::vector<WeightedMinimum> SetTwins(CachedPair* pair, const PoseVector& theta,
                                      double yaw_reported, double yaw_twin) {
  WeightedMinimum reported, twin;
  reported.theta = twin.theta = theta;
  reported.theta[2] = std::remainder(theta[2] + yaw_reported, 2 * M_PI);
  twin.theta[2] = std::remainder(theta[2] + yaw_twin, 2 * M_PI);
  reported.covariance = twin.covariance = PoseMatrix::Identity() * 1e-4;
  reported.weight = twin.weight = reported.selection_weight = twin.selection_weight = 0.5;
  pair->minima = {reported, twin};
  pair->theta_g = reported.theta;
  pair->lambda_g = MixtureCovarianceAbout(pair->minima, 0).diagonal().cwiseInverse();
  pair->sigma_scale = PoseVector::Ones();
  return pair->minima;
}

// Geometry with two minima that fit alike: the reported one 0.5 rad off the network's yaw, its
// twin at the network's pose. The fusion must run against the twin, and with the choice off
// against the reported one, as before.
TEST(EstimateWithNetwork, FusesWithTheMinimumTheNetworkMakesLikeliest) {
  torch::manual_seed(3);
  NetConfig config = testing::TinyNet();
  config.gate.choose_minimum = true;
  PoseNet net(config);
  CachedPair pair = testing::SyntheticCachedPair(1);
  ASSERT_TRUE(pair.geometry_ok());
  const NetworkEstimate alone = EstimateWithNetwork(net, pair);
  EXPECT_EQ(alone.geometric_minima, 0);

  // The reported minimum 0.5 rad off in yaw, the twin at the network's pose.
  const WeightedMinimum twin = SetTwins(&pair, alone.theta_d, 0.5, 0.0)[1];

  const NetworkEstimate chosen = EstimateWithNetwork(net, pair);
  EXPECT_EQ(chosen.geometric_minima, 2);
  EXPECT_EQ(chosen.geometric_minimum, 1);
  EXPECT_GT(chosen.geometric_minimum_share, 0.9);
  EXPECT_NEAR(chosen.theta_f[2], twin.theta[2], 1e-5);  // both branches agree there

  FusionGateOptions gate = net->config().gate;
  gate.choose_minimum = false;
  net->set_gate(gate);
  const NetworkEstimate kept = EstimateWithNetwork(net, pair);
  EXPECT_EQ(kept.geometric_minima, 2);  // fused against the reported one, under its own sigma
  EXPECT_EQ(kept.geometric_minimum, 0);
  EXPECT_GT(std::abs(std::remainder(kept.theta_f[2] - twin.theta[2], 2 * M_PI)), 1e-3);
  EXPECT_EQ(kept.theta_d, chosen.theta_d);  // the network's own estimate does not move
}

// Twins 0.1 rad either side of the network's yaw: under the mixture's sigma the network pulls the
// fused yaw off the reported minimum towards a point between them that fits neither; under the
// minimum's own sigma it stays at the minimum, and the fused sigma spans the twin again.
TEST(EstimateWithNetwork, UnderTheMinimumsOwnSigmaTheFusionStaysAtAMinimum) {
  torch::manual_seed(3);
  PoseNet net(testing::TinyNet());
  CachedPair pair = testing::SyntheticCachedPair(1);
  ASSERT_TRUE(pair.geometry_ok());
  const PoseVector theta_d = EstimateWithNetwork(net, pair).theta_d;
  const WeightedMinimum reported = SetTwins(&pair, theta_d, 0.1, -0.1)[0];

  const NetworkEstimate own = EstimateWithNetwork(net, pair);  // the default
  FusionGateOptions gate = net->config().gate;
  gate.own_minimum_sigma = false;
  net->set_gate(gate);
  const NetworkEstimate mixture = EstimateWithNetwork(net, pair);
  EXPECT_EQ(own.geometric_minima, 2);
  EXPECT_EQ(own.geometric_minimum, 0);
  EXPECT_TRUE(own.geometric_minimum_own_sigma);
  EXPECT_FALSE(own.gate_rejected[2] && mixture.gate_rejected[2]);  // the network was let through
  const double moved_mixture =
      std::abs(std::remainder(mixture.theta_f[2] - reported.theta[2], 2 * M_PI));
  const double moved_own = std::abs(std::remainder(own.theta_f[2] - reported.theta[2], 2 * M_PI));
  EXPECT_GT(moved_mixture, 10.0 * moved_own);
  EXPECT_LT(moved_own, 0.01);
  // The fused yaw's variance holds the twin's spread: at least half of 0.2^2.
  EXPECT_GT(1.0 / own.lambda_f[2], 0.5 * 0.2 * 0.2 * 0.99);
  EXPECT_EQ(own.theta_d, mixture.theta_d);
}

}  // namespace
}  // namespace uafusion
