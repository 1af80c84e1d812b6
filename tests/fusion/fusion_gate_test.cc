#include "uafusion/fusion/fusion_gate.h"

#include <gtest/gtest.h>

#include <cmath>

#include "uafusion/util/statistics.h"

namespace uafusion {
namespace {

torch::Tensor Row(std::initializer_list<double> v) {
  return torch::tensor(std::vector<double>(v), torch::kFloat64).unsqueeze(0);
}
torch::Tensor Log(std::initializer_list<double> lambda) { return LogInverseVariance(Row(lambda)); }

FusionGateOptions Gate(FusionGate mode, double p = 0.99) {
  FusionGateOptions g;
  g.mode = mode;
  g.probability = p;
  return g;
}

// sigma_g = 0.01 rad everywhere, sigma_d = 0.02 rad: the joint sigma is sqrt(5) * 0.01.
const std::initializer_list<double> kLambdaG = {1e4, 1e4, 1e4, 1e4, 1e4};
const std::initializer_list<double> kLambdaD = {2500, 2500, 2500, 2500, 2500};

TEST(FusionGate, InnovationChiSquareEqualsTheDoubleReferenceAcrossPi) {
  const torch::Tensor tg = Row({0.5, M_PI - 0.01, -M_PI + 0.01, 0.2, -0.3});
  const torch::Tensor td = Row({0.52, -M_PI + 0.01, M_PI - 0.02, 0.25, -0.3});
  const torch::Tensor chi2 = InnovationChiSquare(tg, Log(kLambdaG), td, Log(kLambdaD));
  const double joint = 1.0 / (1.0 / 1e4 + 1.0 / 2500);
  const double d[5] = {0.02, 0.02, -0.03, 0.05, 0.0};  // circular: across +-pi, not 2 pi
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(chi2[0][k].item<double>(), d[k] * d[k] * joint, 1e-9);
}

TEST(FusionGate, NoneIsThePlainFusion) {
  const torch::Tensor tg = Row({0.5, 0.1, 0.0, 0.0, 0.0}), td = Row({1.5, 2.0, 1.0, 1.0, 1.0});
  const GatedFusion g = FuseWithGate(tg, Log(kLambdaG), td, Log(kLambdaD), Gate(FusionGate::kNone));
  const FusedPose f = FusePose(tg, Log(kLambdaG), td, Log(kLambdaD));
  EXPECT_TRUE(torch::equal(g.fused.theta, f.theta));
  EXPECT_TRUE(torch::equal(g.fused.log_lambda, f.log_lambda));
  EXPECT_FALSE(g.rejected.any().item<bool>());
}

TEST(FusionGate, FarOffBranchWithSmallSigmaGetsNoWeight) {
  // The network is 30 degrees off in yaw with sigma 1.1 degrees: chi2 ~ 540.
  const torch::Tensor tg = Row({0.5, 0.1, 0.0, 0.0, 0.0}), td = Row({0.5, 0.1, 0.52, 0.0, 0.0});
  for (FusionGate mode : {FusionGate::kPair, FusionGate::kParameter}) {
    const GatedFusion g = FuseWithGate(tg, Log(kLambdaG), td, Log(kLambdaD), Gate(mode));
    const double weight_yaw = g.fused.weight_g[0][2].item<double>();
    EXPECT_EQ(weight_yaw, 1.0) << ToString(mode);
    EXPECT_EQ(g.fused.theta[0][2].item<double>(), 0.0) << ToString(mode);
    // The fused sigma is geometry's, not the smaller plain-fusion one.
    EXPECT_NEAR(std::exp(g.fused.log_lambda[0][2].item<double>()), 1e4, 1e-6) << ToString(mode);
    EXPECT_TRUE(g.rejected[0][2].item<bool>());
    // The pair gate rejects all five; the parameter gate only the inconsistent one.
    EXPECT_EQ(g.rejected[0][0].item<bool>(), mode == FusionGate::kPair);
  }
}

TEST(FusionGate, ConsistentBranchIsFusedAsBefore) {
  // Half a joint sigma apart in every parameter: chi2 = 5 / 4, far below both thresholds.
  const double half = 0.5 * std::sqrt(1.0 / 1e4 + 1.0 / 2500);
  const torch::Tensor tg = Row({0.5, 0.1, 0.0, 0.0, 0.0});
  const torch::Tensor td = Row({0.5 + half, 0.1 + half, half, half, half});
  const FusedPose plain = FusePose(tg, Log(kLambdaG), td, Log(kLambdaD));
  for (FusionGate mode : {FusionGate::kPair, FusionGate::kParameter}) {
    const GatedFusion g = FuseWithGate(tg, Log(kLambdaG), td, Log(kLambdaD), Gate(mode));
    EXPECT_FALSE(g.rejected.any().item<bool>());
    EXPECT_TRUE(torch::allclose(g.fused.theta, plain.theta));
    EXPECT_NEAR(g.nis.item<double>(), 1.25, 1e-9);
  }
}

TEST(FusionGate, ThresholdIsTheChiSquareQuantile) {
  EXPECT_NEAR(Gate(FusionGate::kPair, 0.99).Threshold(), ChiSquareQuantile(0.99, 5), 1e-12);
  EXPECT_NEAR(Gate(FusionGate::kParameter, 0.99).Threshold(), 6.634897, 1e-6);
  // Just above and below the pair threshold, along one parameter.
  const double joint_sigma = std::sqrt(1.0 / 1e4 + 1.0 / 2500);
  const double t = std::sqrt(Gate(FusionGate::kPair).Threshold()) * joint_sigma;
  const torch::Tensor tg = Row({0.5, 0.1, 0.0, 0.0, 0.0});
  const GatedFusion below = FuseWithGate(tg, Log(kLambdaG), Row({0.5, 0.1, 0.99 * t, 0.0, 0.0}),
                                         Log(kLambdaD), Gate(FusionGate::kPair));
  const GatedFusion above = FuseWithGate(tg, Log(kLambdaG), Row({0.5, 0.1, 1.01 * t, 0.0, 0.0}),
                                         Log(kLambdaD), Gate(FusionGate::kPair));
  EXPECT_FALSE(below.rejected.any().item<bool>());
  EXPECT_TRUE(above.rejected.all().item<bool>());
}

TEST(FusionGate, FailedGeometryLetsTheNetworkThrough) {
  const torch::Tensor tg = Row({0, 0, 0, 0, 0}), td = Row({1.0, 2.0, 0.5, 0.4, 0.3});
  const torch::Tensor none = Log({0, 0, 0, 0, 0});  // lambda_g = 0: geometry failed
  for (FusionGate mode : {FusionGate::kPair, FusionGate::kParameter}) {
    const GatedFusion g = FuseWithGate(tg, none, td, Log(kLambdaD), Gate(mode));
    EXPECT_FALSE(g.rejected.any().item<bool>());
    EXPECT_TRUE(torch::allclose(g.fused.theta, td));
  }
}

TEST(FusionGate, BadProbabilityThrows) {
  const torch::Tensor z = Row({0, 0, 0, 0, 0});
  EXPECT_THROW(FuseWithGate(z, z, z, z, Gate(FusionGate::kPair, 1.0)), std::invalid_argument);
}

}  // namespace
}  // namespace uafusion
