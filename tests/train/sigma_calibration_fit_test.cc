#include "uafusion/train/sigma_calibration_fit.h"

#include <gtest/gtest.h>

#include <random>

#include "torch_util.h"
#include "uafusion/train/inference.h"

namespace uafusion {
namespace {

// Pairs whose errors are Gaussian with sigma_g and sigma_d per parameter, while the branches
// report sigma_g / shrink_g and sigma_d / shrink_d; geometry fails on every tenth.
std::vector<CalibrationSample> Samples(int n, double shrink_g, double shrink_d, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.3, 2.8);
  const PoseVector sigma_g = (PoseVector() << 0.02, 0.03, 0.002, 0.003, 0.001).finished();
  const PoseVector sigma_d = (PoseVector() << 0.3, 0.4, 0.05, 0.05, 0.04).finished();
  std::vector<CalibrationSample> out;
  for (int i = 0; i < n; ++i) {
    CalibrationSample s;
    s.theta_gt << u(rng), u(rng) - 1.5, 0.1 * g(rng), 0.1 * g(rng), 0.1 * g(rng);
    s.geometry_ok = i % 10 != 0;
    for (int p = 0; p < 5; ++p) {
      s.theta_g[p] = s.theta_gt[p] + sigma_g[p] * g(rng);
      s.theta_d[p] = s.theta_gt[p] + sigma_d[p] * g(rng);
      s.lambda_g[p] = std::pow(shrink_g / sigma_g[p], 2);
      s.lambda_d[p] = std::pow(shrink_d / sigma_d[p], 2);
    }
    out.push_back(s);
  }
  return out;
}

TEST(SigmaCalibrationFit, RecoversASigmaShrunkThreeTimes) {
  const auto samples = Samples(2000, 3.0, 1.0, 5);
  std::string error;
  const auto c = FitSigmaCalibration(samples, CalibrationOptions{}, "synthetic", &error);
  ASSERT_TRUE(c.has_value()) << error;
  CalibrationOptions reweight;
  reweight.reweight = true;
  const auto r = FitSigmaCalibration(samples, reweight, "synthetic", &error);
  ASSERT_TRUE(r.has_value()) << error;
  for (int p = 0; p < 5; ++p) {
    EXPECT_NEAR(c->geometric_scale[p], 3.0, 0.3) << kPoseParamNames[p];  // within 10%
    EXPECT_NEAR(c->network_scale[p], 1.0, 0.1) << kPoseParamNames[p];
    // The weights stay; the fused variance is that of the weighted mean under both branches'
    // calibrated sigma, so nothing is left for the fused scale, with or without reweighting.
    EXPECT_NEAR(c->fused_scale[p], 1.0, 0.1) << kPoseParamNames[p];
    EXPECT_EQ(r->geometric_scale[p], c->geometric_scale[p]);
    EXPECT_NEAR(r->fused_scale[p], 1.0, 0.1) << kPoseParamNames[p];  // honest inputs fuse honestly
  }
  EXPECT_FALSE(c->reweight);
  EXPECT_TRUE(r->reweight);
  EXPECT_EQ(c->fit_pairs, 1000);
  EXPECT_EQ(c->source, "synthetic");
  // Held out: over-confident before (a third of sigma: ~26% within 1 sigma), honest after.
  const auto& before = c->report["before"]["geometric"]["alpha"];
  const auto& after = c->report["after"]["geometric"]["alpha"];
  EXPECT_LT(before["within_1_sigma"].get<double>(), 0.35);
  EXPECT_NEAR(after["within_1_sigma"].get<double>(), 0.683, 0.05);
  EXPECT_NEAR(after["within_2_sigma"].get<double>(), 0.954, 0.03);
  EXPECT_NEAR(c->report["after"]["fused"]["beta"]["within_1_sigma"].get<double>(), 0.683, 0.05);
}

// Where geometry fails the fused estimate is the network's, so its sigma takes the network's
// scale: a network 3x over-confident (geometry honest) gives honest fused sigma on those pairs,
// which the fused scale alone (fitted where geometry dominates) could not.
TEST(SigmaCalibrationFit, WhereGeometryFailedTheFusedSigmaIsTheNetworksCalibratedOne) {
  const auto samples = Samples(3000, 1.0, 3.0, 9);
  std::string error;
  const auto c = FitSigmaCalibration(samples, CalibrationOptions{}, "synthetic", &error);
  ASSERT_TRUE(c.has_value()) << error;
  std::vector<CalibrationSample> failed;
  for (const CalibrationSample& s : samples)
    if (!s.geometry_ok) failed.push_back(s);
  ASSERT_EQ(failed.size(), 300u);
  const ParameterZScores before = ZScores(failed, "fused", SigmaCalibration{}, FusionGateOptions{});
  const ParameterZScores after = ZScores(failed, "fused", *c, FusionGateOptions{});
  for (int p = 0; p < 5; ++p) {
    EXPECT_NEAR(c->network_scale[p], 3.0, 0.3) << kPoseParamNames[p];
    EXPECT_NEAR(c->fused_scale[p], 1.0, 0.1) << kPoseParamNames[p];
    EXPECT_LT(ShareWithin(before[p], 1.0), 0.35) << kPoseParamNames[p];
    EXPECT_NEAR(ShareWithin(after[p], 1.0), 0.683, 0.06) << kPoseParamNames[p];
    EXPECT_NEAR(ShareWithin(after[p], 2.0), 0.954, 0.04) << kPoseParamNames[p];
  }
  // The same rule with reweighting: the network's scale applies once, before the fusion.
  CalibrationOptions reweight;
  reweight.reweight = true;
  const auto r = FitSigmaCalibration(samples, reweight, "synthetic", &error);
  ASSERT_TRUE(r.has_value()) << error;
  const ParameterZScores after_r = ZScores(failed, "fused", *r, FusionGateOptions{});
  for (int p = 0; p < 5; ++p)
    EXPECT_NEAR(ShareWithin(after_r[p], 1.0), 0.683, 0.06) << kPoseParamNames[p];
}

// The network honest where geometry gave a pose and 3x over-confident where it gave none (it is on
// its own on the hard pairs): one scale for both is decided by the many easy pairs and misses the
// hard ones; fitted per regime, each recovers its own factor, and the pairs where geometry failed
// get honest network and fused sigma.
TEST(SigmaCalibrationFit, PerRegimeNetworkScaleRecoversEachRegimesFactor) {
  // Geometry fails on 3 pairs in 10 here, so that each regime has over 1,000 pairs to fit on.
  auto samples = Samples(8000, 1.0, 1.0, 21);
  for (size_t i = 0; i < samples.size(); ++i) {
    samples[i].geometry_ok = i % 10 >= 3;
    if (!samples[i].geometry_ok) samples[i].lambda_d *= 9.0;
  }
  std::string error;
  const auto pooled = FitSigmaCalibration(samples, CalibrationOptions{}, "synthetic", &error);
  ASSERT_TRUE(pooled.has_value()) << error;
  CalibrationOptions o;
  o.network_per_regime = true;
  const auto c = FitSigmaCalibration(samples, o, "synthetic", &error);
  ASSERT_TRUE(c.has_value()) << error;
  ASSERT_TRUE(c->network_scale_without_geometry.has_value());
  EXPECT_FALSE(pooled->network_scale_without_geometry.has_value());
  const auto& hard_before = c->report["before_without_geometry"];
  const auto& hard_after = c->report["after_without_geometry"];
  const auto& pooled_after = pooled->report["after_without_geometry"];
  const int held_out_failed = c->report["held_out_pairs_without_geometry"].get<int>();
  EXPECT_GT(held_out_failed, 1000);
  EXPECT_LT(held_out_failed, 1400);
  for (int p = 0; p < 5; ++p) {
    const char* name = kPoseParamNames[p];
    EXPECT_NEAR(c->network_scale[p], 1.0, 0.1) << name;
    EXPECT_NEAR((*c->network_scale_without_geometry)[p], 3.0, 0.3) << name;  // within 10%
    EXPECT_LT(pooled->network_scale[p], 2.0) << name;  // the easy pairs decide the pooled scale
    EXPECT_EQ(c->NetworkScale(true)[p], c->network_scale[p]);
    EXPECT_EQ(c->NetworkScale(false)[p], (*c->network_scale_without_geometry)[p]);
    for (const char* branch : {"dnn", "fused"}) {
      EXPECT_LT(hard_before[branch][name]["within_1_sigma"].get<double>(), 0.35) << name;
      EXPECT_LT(pooled_after[branch][name]["within_1_sigma"].get<double>(), 0.55) << name;
      EXPECT_NEAR(hard_after[branch][name]["within_1_sigma"].get<double>(), 0.683, 0.08) << name;
      EXPECT_NEAR(hard_after[branch][name]["within_2_sigma"].get<double>(), 0.954, 0.05) << name;
    }
  }
  // The calibration travels in the model file's JSON, and only where it was fitted.
  EXPECT_TRUE(ToJson(*c).contains("network_scale_without_geometry"));
  EXPECT_FALSE(ToJson(*pooled).contains("network_scale_without_geometry"));
  const SigmaCalibration back = SigmaCalibrationFromJson(ToJson(*c));
  EXPECT_EQ(*back.network_scale_without_geometry, *c->network_scale_without_geometry);
  // Too few pairs where geometry failed to fit them apart: an error that says so.
  std::vector<CalibrationSample> few;  // 200 pairs with geometry, 7 without: < 8 in any split
  int with = 0, without = 0;
  for (const CalibrationSample& s : samples)
    if (s.geometry_ok ? with++ < 200 : without++ < 7) few.push_back(s);
  ASSERT_EQ(few.size(), 207u);
  EXPECT_FALSE(FitSigmaCalibration(few, o, "synthetic", &error).has_value());
  EXPECT_NE(error.find("network-per-regime, on the pairs where geometry gave no pose"),
            std::string::npos)
      << error;
  o.fit_network = false;
  EXPECT_THROW(o.Check(), std::invalid_argument);
}

TEST(SigmaCalibrationFit, BranchesLeftOutKeepScaleOne) {
  const auto samples = Samples(1000, 3.0, 3.0, 4);
  CalibrationOptions o;
  o.fit_geometric = o.fit_fused = false;
  std::string error;
  const auto c = FitSigmaCalibration(samples, o, "synthetic", &error);
  ASSERT_TRUE(c.has_value()) << error;
  EXPECT_EQ(c->geometric_scale, PoseVector::Ones());
  EXPECT_EQ(c->fused_scale, PoseVector::Ones());
  for (int p = 0; p < 5; ++p) EXPECT_NEAR(c->network_scale[p], 3.0, 0.3) << kPoseParamNames[p];
  o.fit_network = false;
  EXPECT_THROW(FitSigmaCalibration(samples, o, "synthetic", &error), std::invalid_argument);
}

TEST(SigmaCalibrationFit, FusionOfCalibratedBranchesFollowsBayes) {
  CalibrationSample s;
  s.geometry_ok = true;
  s.theta_g << 1.0, 0.5, 0.1, 0.0, 0.0;
  s.theta_d << 1.2, 0.5, 0.1, 0.0, 0.0;
  s.lambda_g = PoseVector::Constant(100.0);
  s.lambda_d = PoseVector::Constant(100.0);
  SigmaCalibration c;
  c.reweight = true;
  c.geometric_scale = PoseVector::Constant(3.0);  // lambda_g -> 100 / 9
  const CalibratedFusion f = FuseCalibrated(s, c, FusionGateOptions{});
  EXPECT_NEAR(f.weight_g[0], (100.0 / 9) / (100.0 / 9 + 100.0), 1e-9);
  EXPECT_NEAR(f.theta_f[0], f.weight_g[0] * 1.0 + (1 - f.weight_g[0]) * 1.2, 1e-9);
  EXPECT_NEAR(f.lambda_f[0], 100.0 / 9 + 100.0, 1e-6);
  s.geometry_ok = false;  // failed geometry: the network passes through
  const CalibratedFusion d = FuseCalibrated(s, c, FusionGateOptions{});
  EXPECT_NEAR(d.theta_f[0], 1.2, 1e-9);
  EXPECT_LT(d.weight_g[0], 1e-30);
  // Without reweighting the scales leave the weights alone (Bayes' 0.5 of the raw lambdas); the
  // fused variance is the weighted mean's under the calibrated sigma (geometry's 3x wider), and
  // the fused scale (sigma doubled) applies on top.
  s.geometry_ok = true;
  c.reweight = false;
  c.fused_scale = PoseVector::Constant(2.0);
  const CalibratedFusion n = FuseCalibrated(s, c, FusionGateOptions{});
  EXPECT_NEAR(n.weight_g[0], 0.5, 1e-12);
  EXPECT_NEAR(n.lambda_f[0], 1.0 / (0.25 * 9.0 / 100 + 0.25 / 100) / 4, 1e-9);
  // The model's gate applies: a network 0.9 rad off in yaw (chi2 40 > 15.1) is rejected.
  s.theta_d[2] = 1.0;
  const CalibratedFusion gated = FuseCalibrated(s, c, FusionGateOptions{});
  EXPECT_TRUE(gated.gate_rejected[2]);
  EXPECT_EQ(gated.theta_f[2], s.theta_g[2]);
  FusionGateOptions none;
  none.mode = FusionGate::kNone;
  EXPECT_FALSE(FuseCalibrated(s, c, none).gate_rejected[2]);
}

// What `pose` and `eval` report (EstimateWithNetwork) follows the same rule as the fit: the
// network's scale in the variance of the fused mean, the fused scale on top where geometry gave a
// pose; the pose does not move.
TEST(SigmaCalibrationFit, InferenceScalesTheFusedSigmaByTheBranchThatGaveIt) {
  torch::manual_seed(3);
  PoseNet net(testing::TinyNet());
  SigmaCalibration c;
  c.network_scale = PoseVector::Constant(4.0);
  c.fused_scale = PoseVector::Constant(0.5);
  // Per regime: where geometry failed the network's sigma 2x wider instead of 4x.
  for (bool per_regime : {false, true}) {
    if (per_regime) c.network_scale_without_geometry = PoseVector::Constant(2.0);
    for (int i : {0, 1}) {  // pair 0: geometry failed; pair 1: it succeeded
      const CachedPair pair = testing::SyntheticCachedPair(i);
      ASSERT_EQ(pair.geometry_ok(), i == 1);
      net->set_calibration(std::nullopt);
      const NetworkEstimate raw = EstimateWithNetwork(net, pair);
      net->set_calibration(c);
      const NetworkEstimate cal = EstimateWithNetwork(net, pair);
      const double d2 = per_regime && !pair.geometry_ok() ? 4.0 : 16.0;  // sigma_d's factor^2
      for (int p = 0; p < 5; ++p) {
        // The variance of the fusion's weighted mean with the network's sigma wider; where
        // geometry gave a pose, the fused scale on top (sigma halved).
        const double w = raw.weight_g[p];
        const double variance =
            pair.geometry_ok()
                ? 0.25 * (w * w / raw.lambda_g[p] + (1 - w) * (1 - w) * d2 / raw.lambda_d[p])
                : d2 / raw.lambda_d[p];
        EXPECT_NEAR(cal.lambda_f[p], 1.0 / variance, 1e-6 / variance) << i << p << per_regime;
        EXPECT_NEAR(cal.lambda_d[p], raw.lambda_d[p] / d2, 1e-9 * raw.lambda_d[p]) << i << p;
        EXPECT_EQ(cal.theta_f[p], raw.theta_f[p]) << i << p;
      }
    }
  }
}

// Labels with an error of their own (0.01 rad in every parameter), honest branches whose sigma
// varies 25-fold over the pairs: a scale alone absorbs the labels' spread, the fit beside it
// keeps it out of the stored sigma and finds it.
TEST(SigmaCalibrationFit, ALabelSpreadIsKeptOutOfTheStoredScales) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double label = 0.01;
  std::vector<CalibrationSample> samples;
  for (int i = 0; i < 3000; ++i) {
    CalibrationSample s;
    const PoseVector truth = (PoseVector() << 1.5, 0.2, 0.1, 0.05, 0.0).finished();
    s.geometry_ok = true;
    const double spread = 0.2 * std::pow(25.0, u(rng));  // x 0.2 .. 5
    for (int p = 0; p < 5; ++p) {
      const double sigma_g = 0.01 * spread, sigma_d = 0.2;
      s.theta_gt[p] = truth[p] + label * g(rng);
      s.theta_g[p] = truth[p] + sigma_g * g(rng);
      s.theta_d[p] = truth[p] + sigma_d * g(rng);
      s.lambda_g[p] = 1.0 / (sigma_g * sigma_g);
      s.lambda_d[p] = 1.0 / (sigma_d * sigma_d);
    }
    samples.push_back(s);
  }
  std::string error;
  const auto plain = FitSigmaCalibration(samples, CalibrationOptions{}, "labels", &error);
  ASSERT_TRUE(plain.has_value()) << error;
  CalibrationOptions o;
  o.label_spread = true;
  const auto c = FitSigmaCalibration(samples, o, "labels", &error);
  ASSERT_TRUE(c.has_value()) << error;
  ASSERT_TRUE(c->report.contains("label_sigma_deg"));
  const double label_deg = label * 180.0 / M_PI;
  for (int p = 0; p < 5; ++p) {
    EXPECT_GT(plain->geometric_scale[p], 1.25) << kPoseParamNames[p];
    EXPECT_NEAR(c->geometric_scale[p], 1.0, 0.15) << kPoseParamNames[p];
    EXPECT_NEAR(c->network_scale[p], 1.0, 0.1) << kPoseParamNames[p];
    EXPECT_NEAR(c->report["label_sigma_deg"][p].get<double>(), label_deg, 0.3 * label_deg)
        << kPoseParamNames[p];
    // Against the labels the honest sigma is too small; with their spread taken out, honest.
    const auto& raw = c->report["after"]["geometric"][kPoseParamNames[p]];
    const auto& truth = c->report["after_labels_removed"]["geometric"][kPoseParamNames[p]];
    EXPECT_LT(raw["within_1_sigma"].get<double>(), 0.6) << kPoseParamNames[p];
    EXPECT_NEAR(truth["within_1_sigma"].get<double>(), 0.683, 0.06) << kPoseParamNames[p];
  }
  o.fit_geometric = false;
  EXPECT_THROW(FitSigmaCalibration(samples, o, "labels", &error), std::invalid_argument);
}

TEST(SigmaCalibrationFit, TooFewPairsIsAnErrorNotAFit) {
  std::string error;
  EXPECT_FALSE(
      FitSigmaCalibration(Samples(10, 1.0, 1.0, 1), CalibrationOptions{}, "x", &error).has_value());
  EXPECT_NE(error.find("give more labelled pairs"), std::string::npos) << error;
  CalibrationOptions bad;
  bad.fit_share = 1.0;
  EXPECT_THROW(FitSigmaCalibration(Samples(100, 1, 1, 1), bad, "x", &error), std::invalid_argument);
}

}  // namespace
}  // namespace uafusion
