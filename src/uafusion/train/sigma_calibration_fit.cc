#include "uafusion/train/sigma_calibration_fit.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numeric>
#include <random>
#include <stdexcept>

#include "uafusion/eval/label_spread_fit.h"
#include "uafusion/fusion/corrected_fusion.h"
#include "uafusion/fusion/fusion_gate.h"
#include "uafusion/util/statistics.h"

namespace uafusion {

void CalibrationOptions::Check() const {
  if (!(fit_share > 0.0 && fit_share < 1.0))
    throw std::invalid_argument("CalibrationOptions: fit_share must be in (0, 1)");
  if (min_fit_samples < 1) throw std::invalid_argument("CalibrationOptions: min_fit_samples < 1");
  if (!fit_geometric && !fit_network && !fit_fused)
    throw std::invalid_argument("CalibrationOptions: no branch to fit");
  if (network_per_regime && !fit_network)
    throw std::invalid_argument("CalibrationOptions: network_per_regime needs fit_network");
  if (label_spread && !fit_geometric)
    throw std::invalid_argument(
        "CalibrationOptions: label_spread is fitted beside the geometric scale (fit_geometric)");
}

namespace {

torch::Tensor Row(const PoseVector& v) {
  return torch::tensor({v[0], v[1], v[2], v[3], v[4]}, torch::kFloat64).view({1, 5});
}

PoseVector FromRow(const torch::Tensor& t) {
  PoseVector v;
  for (int j = 0; j < 5; ++j) v[j] = t[0][j].item<double>();
  return v;
}

const std::vector<std::string> kBranches = {"geometric", "dnn", "fused"};

}  // namespace

PoseVector ReportedFusedInverseVariance(bool geometry_ok, const PoseVector& lambda_g,
                                        const PoseVector& variance_scale_g,
                                        const PoseVector& lambda_d,
                                        const PoseVector& variance_scale_d,
                                        const PoseVector& weight_g, const PoseVector& lambda_f,
                                        const PoseVector& fused_scale) {
  const PoseVector corrected =
      CorrectedFusedInverseVariance(geometry_ok ? lambda_g : PoseVector::Zero(), variance_scale_g,
                                    lambda_d, variance_scale_d, weight_g, lambda_f);
  return geometry_ok ? ScaleInverseVariances(corrected, fused_scale) : corrected;
}

CalibratedFusion FuseCalibrated(const CalibrationSample& s, const SigmaCalibration& c,
                                const FusionGateOptions& gate) {
  const PoseVector ones = PoseVector::Ones();
  // With reweighting the branch scales enter the fusion's inputs; without, only its reported
  // variance (the fusion weighed lambda_g and lambda_d as the model gave them).
  const PoseVector& fusion_scale_g = c.reweight ? c.geometric_scale : ones;
  const PoseVector& network_scale = c.NetworkScale(s.geometry_ok);
  const PoseVector& fusion_scale_d = c.reweight ? network_scale : ones;
  const PoseVector variance_scale_g =
      c.reweight ? s.sigma_scale : s.sigma_scale.cwiseProduct(c.geometric_scale);
  const PoseVector& variance_scale_d = c.reweight ? ones : network_scale;
  const PoseVector lambda_g =
      s.geometry_ok ? ScaleInverseVariances(s.lambda_g, fusion_scale_g) : PoseVector::Zero();
  const PoseVector lambda_d = ScaleInverseVariances(s.lambda_d, fusion_scale_d);
  const GatedFusion g = FuseWithGate(Row(s.theta_g), LogInverseVariance(Row(lambda_g)),
                                     Row(s.theta_d), LogInverseVariance(Row(lambda_d)), gate);
  CalibratedFusion out;
  out.theta_f = FromRow(g.fused.theta);
  out.weight_g = FromRow(g.fused.weight_g);
  out.lambda_f = ReportedFusedInverseVariance(
      s.geometry_ok, lambda_g, variance_scale_g, lambda_d, variance_scale_d, out.weight_g,
      FromRow(torch::exp(g.fused.log_lambda)), c.fused_scale);
  out.gate_chi2 = FromRow(g.chi2);
  for (int p = 0; p < kNumPoseParams; ++p) out.gate_rejected[p] = g.rejected[0][p].item<bool>();
  return out;
}

ParameterErrors BranchErrors(const std::vector<CalibrationSample>& samples,
                             const std::string& branch, const SigmaCalibration& c,
                             const FusionGateOptions& gate) {
  ParameterErrors out;
  for (const CalibrationSample& s : samples) {
    PoseVector theta, lambda;
    if (branch == "geometric") {
      if (!s.geometry_ok) continue;
      theta = s.theta_g;
      lambda = ScaleInverseVariances(s.lambda_g.cwiseQuotient(s.sigma_scale.cwiseAbs2()),
                                     c.geometric_scale);
    } else if (branch == "dnn") {
      theta = s.theta_d;
      lambda = ScaleInverseVariances(s.lambda_d, c.NetworkScale(s.geometry_ok));
    } else if (branch == "fused") {
      const CalibratedFusion f = FuseCalibrated(s, c, gate);
      theta = f.theta_f;
      lambda = f.lambda_f;
    } else {
      throw std::invalid_argument("BranchErrors: unknown branch '" + branch + "'");
    }
    const PoseVector e = ThetaDifference(s.theta_gt, theta);
    for (int p = 0; p < kNumPoseParams; ++p)
      if (lambda[p] > 0.0 && std::isfinite(lambda[p])) {
        out[p].error.push_back(e[p]);
        out[p].inv_sigma.push_back(std::sqrt(lambda[p]));
      }
  }
  return out;
}

ParameterZScores ZScores(const std::vector<CalibrationSample>& samples, const std::string& branch,
                         const SigmaCalibration& c, const FusionGateOptions& gate,
                         const PoseVector& label_sigma) {
  const ParameterErrors errors = BranchErrors(samples, branch, c, gate);
  ParameterZScores z;
  for (int p = 0; p < kNumPoseParams; ++p) {
    const ErrorsAndSigmas& b = errors[p];
    for (size_t i = 0; i < b.error.size(); ++i)
      z[p].push_back(label_sigma[p] == 0.0
                         ? b.error[i] * b.inv_sigma[i]
                         : b.error[i] / std::hypot(1.0 / b.inv_sigma[i], label_sigma[p]));
  }
  return z;
}

namespace {

// The seeded split: the first round(fit_share * n) of a shuffle are fitted on.
void Split(const std::vector<CalibrationSample>& all, const CalibrationOptions& o,
           std::vector<CalibrationSample>* fit, std::vector<CalibrationSample>* held_out) {
  std::vector<size_t> order(all.size());
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(o.seed);
  std::shuffle(order.begin(), order.end(), rng);
  const size_t n_fit = static_cast<size_t>(std::lround(o.fit_share * all.size()));
  for (size_t k = 0; k < order.size(); ++k) (k < n_fit ? fit : held_out)->push_back(all[order[k]]);
}

std::vector<double> Sigmas(const ErrorsAndSigmas& b) {
  std::vector<double> s;
  for (double v : b.inv_sigma) s.push_back(1.0 / v);
  return s;
}

// The scale of one branch per parameter, beside the labels' spread: fitted with it where
// fit_label_spread (into *label_sigma), else with *label_sigma as given (0: none). False with
// *error when a parameter has too few samples.
bool FitBranch(const std::vector<CalibrationSample>& fit, const std::string& branch,
               const SigmaCalibration& c, const CalibrationOptions& o, bool fit_label_spread,
               PoseVector* label_sigma, PoseVector* scale, std::string* error) {
  const int min_samples = o.min_fit_samples;
  const ParameterErrors all = BranchErrors(fit, branch, c, o.gate);
  for (int p = 0; p < kNumPoseParams; ++p) {
    const ErrorsAndSigmas& b = all[p];
    if (static_cast<int>(b.error.size()) < min_samples) {
      *error = "calibrate: " + std::to_string(b.error.size()) + " " + branch + " samples of " +
               kPoseParamNames[p] + " in the fitting split, need " + std::to_string(min_samples) +
               " (give more labelled pairs)";
      return false;
    }
    if (fit_label_spread) {
      const SigmaScaleAndLabelSpread f = FitSigmaScaleAndLabelSpread(b.error, Sigmas(b));
      (*scale)[p] = f.scale;
      (*label_sigma)[p] = f.label_sigma;
    } else if ((*label_sigma)[p] > 0.0) {
      (*scale)[p] = FitSigmaScaleBesideLabelSpread(b.error, Sigmas(b), (*label_sigma)[p]);
    } else {
      std::vector<double> z;
      for (size_t i = 0; i < b.error.size(); ++i) z.push_back(b.error[i] * b.inv_sigma[i]);
      (*scale)[p] = FitSigmaScale(z);
    }
  }
  return true;
}

// The samples where geometry gave a pose (ok) or did not.
std::vector<CalibrationSample> WhereGeometry(const std::vector<CalibrationSample>& samples,
                                             bool ok) {
  std::vector<CalibrationSample> out;
  std::copy_if(samples.begin(), samples.end(), std::back_inserter(out),
               [ok](const CalibrationSample& s) { return s.geometry_ok == ok; });
  return out;
}

// The network's scale: one over every pair, or with network_per_regime one where geometry gave a
// pose and one where it did not, each fitted on its own pairs.
bool FitNetwork(const std::vector<CalibrationSample>& fit, const CalibrationOptions& o,
                PoseVector* label_sigma, SigmaCalibration* c, std::string* error) {
  if (!o.network_per_regime)
    return FitBranch(fit, "dnn", *c, o, false, label_sigma, &c->network_scale, error);
  // Each regime on its own pairs; an error says which regime was short of them.
  const auto fit_regime = [&](bool geometry_ok, PoseVector* scale) {
    if (FitBranch(WhereGeometry(fit, geometry_ok), "dnn", *c, o, false, label_sigma, scale, error))
      return true;
    *error += geometry_ok ? " (--network-per-regime, on the pairs where geometry gave a pose)"
                          : " (--network-per-regime, on the pairs where geometry gave no pose)";
    return false;
  };
  if (!fit_regime(true, &c->network_scale)) return false;
  c->network_scale_without_geometry = PoseVector::Ones();
  return fit_regime(false, &*c->network_scale_without_geometry);
}

// Coverage on the held-out split under c, per branch (of `branches`) and parameter.
nlohmann::json Coverage(const std::vector<CalibrationSample>& held_out, const SigmaCalibration& c,
                        const FusionGateOptions& gate,
                        const PoseVector& label_sigma = PoseVector::Zero(),
                        const std::vector<std::string>& branches = kBranches) {
  nlohmann::json out;
  for (const std::string& branch : branches) {
    const ParameterZScores all = ZScores(held_out, branch, c, gate, label_sigma);
    for (int p = 0; p < kNumPoseParams; ++p) {
      const std::vector<double>& z = all[p];
      std::vector<double> z2;
      for (double v : z) z2.push_back(v * v);
      out[branch][kPoseParamNames[p]] = {{"samples", z.size()},
                                         {"within_1_sigma", ShareWithin(z, 1.0)},
                                         {"within_2_sigma", ShareWithin(z, 2.0)},
                                         {"median_z2", Median(z2)}};
    }
  }
  return out;
}

}  // namespace

std::optional<SigmaCalibration> FitSigmaCalibration(const std::vector<CalibrationSample>& samples,
                                                    const CalibrationOptions& options,
                                                    const std::string& source, std::string* error) {
  options.Check();
  std::vector<CalibrationSample> fit, held_out;
  Split(samples, options, &fit, &held_out);
  SigmaCalibration c;
  c.reweight = options.reweight;
  c.source = source;
  c.fit_pairs = static_cast<int>(fit.size());
  // The fused scale belongs to the pairs where geometry gave a pose (FuseCalibrated), and so does
  // the network's when it is fitted per regime.
  const std::vector<CalibrationSample> fit_with_geometry = WhereGeometry(fit, true);
  // The labels' spread is seen beside geometry's sigma (the smallest); the other branches are
  // fitted beside it.
  PoseVector label_sigma = PoseVector::Zero();
  if ((options.fit_geometric && !FitBranch(fit, "geometric", c, options, options.label_spread,
                                           &label_sigma, &c.geometric_scale, error)) ||
      (options.fit_network && !FitNetwork(fit, options, &label_sigma, &c, error)) ||
      (options.fit_fused && !FitBranch(fit_with_geometry, "fused", c, options, false, &label_sigma,
                                       &c.fused_scale, error)))
    return std::nullopt;
  SigmaCalibration identity;
  identity.reweight = c.reweight;
  const nlohmann::json before = Coverage(held_out, identity, options.gate);
  const std::vector<CalibrationSample> held_out_failed = WhereGeometry(held_out, false);
  c.report = {{"held_out_pairs", held_out.size()},
              {"before", before},
              {"after", Coverage(held_out, c, options.gate)},
              {"held_out_pairs_without_geometry", held_out_failed.size()},
              {"gate", ToString(options.gate.mode)},
              {"fit_share", options.fit_share},
              {"seed", options.seed}};
  if (!held_out_failed.empty()) {
    // There both the network and the fusion are the network's; geometry has no samples.
    const std::vector<std::string> network = {"dnn", "fused"};
    c.report["before_without_geometry"] =
        Coverage(held_out_failed, identity, options.gate, PoseVector::Zero(), network);
    c.report["after_without_geometry"] =
        Coverage(held_out_failed, c, options.gate, PoseVector::Zero(), network);
  }
  if (options.label_spread) {
    // Against the truth: the labels' spread taken out of the errors' (not stored in the scales).
    c.report["label_sigma_deg"] = nlohmann::json::array();
    for (int p = 0; p < kNumPoseParams; ++p)
      c.report["label_sigma_deg"].push_back(label_sigma[p] * 180.0 / M_PI);
    c.report["before_labels_removed"] = Coverage(held_out, identity, options.gate, label_sigma);
    c.report["after_labels_removed"] = Coverage(held_out, c, options.gate, label_sigma);
  }
  c.Check();
  return c;
}

}  // namespace uafusion
