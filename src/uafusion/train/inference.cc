#include "uafusion/train/inference.h"

#include <optional>

#include "uafusion/eval/sigma_calibration.h"
#include "uafusion/fusion/corrected_fusion.h"
#include "uafusion/fusion/minimum_choice.h"
#include "uafusion/train/pose_step.h"
#include "uafusion/train/sigma_calibration_fit.h"
#include "uafusion/util/timer.h"

namespace uafusion {

namespace {
PoseVector Row(const torch::Tensor& t) {
  const torch::Tensor d = t.to(torch::kFloat64).contiguous();
  PoseVector v;
  for (int j = 0; j < 5; ++j) v[j] = d[j].item<double>();
  return v;
}
// The fusion of the calibrated branches (the same function `uafusion calibrate` fitted the fused
// scale through), for a calibration that reweights.
void Refuse(const SigmaCalibration& c, const FusionGateOptions& gate, const NetworkInput& input,
            NetworkEstimate* e) {
  CalibrationSample s;
  s.geometry_ok = input.geometry_ok();
  s.theta_g = input.theta_g;
  s.lambda_g = input.lambda_g;
  s.sigma_scale = input.sigma_scale;
  s.theta_d = e->theta_d;
  s.lambda_d = e->lambda_d;
  const CalibratedFusion f = FuseCalibrated(s, c, gate);
  e->theta_f = f.theta_f;
  e->lambda_f = f.lambda_f;
  e->weight_g = f.weight_g;
  e->gate_chi2 = f.gate_chi2;
  e->gate_rejected = f.gate_rejected;
}

// Without reweighting: the variance of the fusion's weighted mean under both branches'
// calibrated sigma (fusion/corrected_fusion.h; where geometry gave no pose, the network's
// calibrated variance), then the fused scale on what remains where geometry gave a pose.
void FuseReportedSigma(const SigmaCalibration& c, const NetworkInput& input, NetworkEstimate* e) {
  e->lambda_f = ReportedFusedInverseVariance(
      input.geometry_ok(), input.lambda_g, input.sigma_scale.cwiseProduct(c.geometric_scale),
      e->lambda_d, c.NetworkScale(input.geometry_ok()), e->weight_g, e->lambda_f, c.fused_scale);
}

// Scales the reported inverse variances. Without c.reweight the pose and the weights stay exactly
// as the network and the fusion gave them.
void ApplyCalibration(const SigmaCalibration& c, const FusionGateOptions& gate,
                      const NetworkInput& input, NetworkEstimate* e) {
  if (c.reweight)
    Refuse(c, gate, input, e);
  else
    FuseReportedSigma(c, input, e);
  e->lambda_g = ScaleInverseVariances(e->lambda_g, c.geometric_scale);
  e->lambda_d = ScaleInverseVariances(e->lambda_d, c.NetworkScale(input.geometry_ok()));
  e->calibrated = true;
  e->calibration_source = c.source;
  e->calibration_pairs = c.fit_pairs;
}

PoseStep RunOne(PoseNet& net, const NetworkInput& input) {
  return RunPoseStep(net, MakePoseBatch({&input}, net->config(), nullptr));
}

// s, fused with `moved` (the same pair, another of geometry's minima): the network runs again
// only where it reads theta_g.
void FuseWithMoved(PoseNet& net, const NetworkInput& moved, PoseStep* s) {
  if (net->config().reads_geometry())
    *s = RunOne(net, moved);
  else
    FuseStepWith(net, MakePoseBatch({&moved}, net->config(), nullptr), s);
}

// Geometry has more than one likely minimum (the planar twin) and the model fuses with sigma.
bool HasTwins(const PoseNet& net, const NetworkInput& input) {
  return input.minima.size() >= 2 && input.geometry_ok() &&
         net->config().uncertainty != UncertaintyMode::kNone;
}

// The input as the fusion of `e` saw it: geometry's minimum e.geometric_minimum in theta_g's
// place, with geometry's sigma about it (the mixture's spread about it, or with own_sigma its own
// first-order sigma); `input` itself where that is the solver's own pose under the mixture's.
NetworkInput FusionInput(const NetworkInput& input, const NetworkEstimate& e, bool own_sigma) {
  if (e.geometric_minimum == 0 && !own_sigma) return input;
  NetworkInput moved = input;
  const size_t k = static_cast<size_t>(e.geometric_minimum);
  moved.theta_g = input.minima.at(k).theta;
  // The plane model's sigma is first order (its sigma_scale is 1).
  moved.lambda_g = own_sigma ? input.minima.at(k).covariance.diagonal().cwiseInverse()
                             : InverseVariancesAbout(input.minima, k);
  return moved;
}

// With gate.choose_minimum, the minimum the network makes likeliest (fusion/minimum_choice.h), in
// *e; the solver's own stays where it is that one. The network's sigma is its calibrated one where
// the model has a calibration.
void ChooseMinimum(const PoseNet& net, const NetworkInput& input, const PoseStep& s,
                   NetworkEstimate* e) {
  PoseVector lambda_d = Row(torch::exp(s.net.log_lambda[0]));
  if (net->calibration())
    lambda_d = ScaleInverseVariances(lambda_d, net->calibration()->NetworkScale(true));
  // A sigma the network cannot state (exp overflowed, or 0) says nothing about the minima.
  if (!lambda_d.allFinite() || !(lambda_d.array() > 0.0).all()) return;
  const MinimumChoice choice = ChooseGeometricMinimum(input.minima, Row(s.net.theta[0]), lambda_d);
  e->geometric_minimum = static_cast<int>(choice.index);
  e->geometric_minimum_share = choice.posterior[choice.index];
}

// Where geometry has twins: the input the fusion runs against (the chosen minimum, or with
// gate.own_minimum_sigma the minimum under its own sigma), and the choice in *e; nothing where
// the solver's own input stays.
std::optional<NetworkInput> WithFusionMinimum(const PoseNet& net, const NetworkInput& input,
                                              const PoseStep& s, NetworkEstimate* e) {
  const FusionGateOptions& gate = net->config().gate;
  if (!HasTwins(net, input) || !(gate.choose_minimum || gate.own_minimum_sigma))
    return std::nullopt;
  e->geometric_minima = static_cast<int>(input.minima.size());
  e->geometric_minimum_own_sigma = gate.own_minimum_sigma;
  if (gate.choose_minimum) ChooseMinimum(net, input, s, e);
  if (e->geometric_minimum == 0 && !gate.own_minimum_sigma) return std::nullopt;
  return FusionInput(input, *e, gate.own_minimum_sigma);
}

}  // namespace

RawNetworkPose RunNetworkAlone(PoseNet& net, const NetworkInput& input) {
  torch::NoGradGuard no_grad;
  net->eval();
  const PoseStep s = RunOne(net, input);
  return {Row(s.net.theta[0]), Row(torch::exp(s.net.log_lambda[0]))};
}

NetworkEstimate EstimateWithNetwork(PoseNet& net, const NetworkInput& given) {
  const Timer timer;
  torch::NoGradGuard no_grad;
  net->eval();
  NetworkEstimate e;
  PoseStep s = RunOne(net, given);
  const std::optional<NetworkInput> moved = WithFusionMinimum(net, given, s, &e);
  if (moved) FuseWithMoved(net, *moved, &s);
  const NetworkInput& input = moved ? *moved : given;
  e.theta_d = Row(s.net.theta[0]);
  e.lambda_d = Row(torch::exp(s.net.log_lambda[0]));
  e.theta_f = Row(s.theta_output[0]);
  e.lambda_f = Row(torch::exp(s.fused.log_lambda[0]));
  e.weight_g = Row(s.fused.weight_g[0]);
  const NetConfig& c = net->config();
  if (c.uncertainty != UncertaintyMode::kNone) {
    e.gate = ToString(c.gate.mode);
    e.gate_threshold = c.gate.mode == FusionGate::kNone ? 0.0 : c.gate.Threshold();
    e.gate_chi2 = Row(s.gate_chi2[0]);
    for (int p = 0; p < kNumPoseParams; ++p)
      e.gate_rejected[p] = s.gate_rejected[0][p].item<bool>();
  }
  // The geometric sigma correction: reported sigma only (fusion/corrected_fusion.h). Geometry's
  // sigma is reported about the minimum fused with: under own_minimum_sigma the mixture's spread
  // about it, what geometry knows, not the own sigma the fusion weighed.
  const bool own_sigma = moved && c.gate.own_minimum_sigma;
  const PoseVector lambda_g_about =
      own_sigma ? InverseVariancesAbout(given.minima, static_cast<size_t>(e.geometric_minimum))
                : input.lambda_g;
  e.lambda_g = lambda_g_about.cwiseQuotient(input.sigma_scale.cwiseAbs2());
  if (c.uncertainty != UncertaintyMode::kNone)
    e.lambda_f = CorrectedFusedInverseVariance(input.lambda_g, input.sigma_scale, e.lambda_d,
                                               PoseVector::Ones(), e.weight_g, e.lambda_f);
  if (net->calibration() && c.uncertainty != UncertaintyMode::kNone)
    ApplyCalibration(*net->calibration(), c.gate, input, &e);
  // Fused against one minimum's own sigma: the other minima's spread goes back into the reported
  // sigma, so it never claims more than geometry knows of the twins.
  if (own_sigma)
    e.lambda_f = WidenFusedByMixture(given.minima, static_cast<size_t>(e.geometric_minimum),
                                     e.theta_f, e.lambda_f);
  e.ms = timer.ElapsedMs();
  return e;
}

}  // namespace uafusion
