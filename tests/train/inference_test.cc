#include "uafusion/train/inference.h"

#include <gtest/gtest.h>

#include <cmath>

#include "torch_util.h"

namespace uafusion {
namespace {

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

  WeightedMinimum reported, twin;
  twin.theta = alone.theta_d;
  reported.theta = alone.theta_d;
  reported.theta[2] = std::remainder(reported.theta[2] + 0.5, 2 * M_PI);
  reported.covariance = twin.covariance = PoseMatrix::Identity() * 1e-4;
  reported.weight = twin.weight = reported.selection_weight = twin.selection_weight = 0.5;
  pair.minima = {reported, twin};
  pair.theta_g = reported.theta;
  pair.lambda_g = MixtureCovarianceAbout(pair.minima, 0).diagonal().cwiseInverse();
  pair.sigma_scale = PoseVector::Ones();

  const NetworkEstimate chosen = EstimateWithNetwork(net, pair);
  EXPECT_EQ(chosen.geometric_minima, 2);
  EXPECT_EQ(chosen.geometric_minimum, 1);
  EXPECT_GT(chosen.geometric_minimum_share, 0.9);
  EXPECT_NEAR(chosen.theta_f[2], twin.theta[2], 1e-5);  // both branches agree there

  FusionGateOptions gate = net->config().gate;
  gate.choose_minimum = false;
  net->set_gate(gate);
  const NetworkEstimate kept = EstimateWithNetwork(net, pair);
  EXPECT_EQ(kept.geometric_minima, 0);
  EXPECT_GT(std::abs(std::remainder(kept.theta_f[2] - twin.theta[2], 2 * M_PI)), 1e-3);
  EXPECT_EQ(kept.theta_d, chosen.theta_d);  // the network's own estimate does not move
}

}  // namespace
}  // namespace uafusion
