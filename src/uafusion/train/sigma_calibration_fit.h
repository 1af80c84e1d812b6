// `uafusion calibrate`: fits per-parameter scales of sigma (eval/sigma_calibration.h) on a user's
// labelled pairs, so that a new camera or domain gets honest sigma without retraining.
//
// The geometric and network scales are fitted on each branch's own z-scores; the branches are
// then fused with the scaled inverse variances (Bayes' rule wants honest inputs) and the fused
// scale is fitted on what remains, on the pairs where geometry gave a pose: where it gave none,
// the fused estimate is the network's (lambda_g = 0), and so is the scale of its sigma. Each fit
// matches the median z^2 to a Gaussian's, so gross failures (a wrong pose with a small sigma) do
// not decide it. A branch left out of the fit keeps scale 1. Coverage before and after is
// reported on pairs that were not fitted on.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "uafusion/eval/sigma_calibration.h"
#include "uafusion/fusion/fusion_gate_options.h"
#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

// One labelled pair: the truth, and both branches as the model gave them (uncalibrated).
struct CalibrationSample {
  PoseVector theta_gt = PoseVector::Zero();
  bool geometry_ok = false;  // geometry gave a pose (else theta_g, lambda_g are unused)
  PoseVector theta_g = PoseVector::Zero(), lambda_g = PoseVector::Zero();  // lambda_g: first order
  PoseVector sigma_scale = PoseVector::Ones();  // geometry's sigma correction (NetworkInput's)
  PoseVector theta_d = PoseVector::Zero(), lambda_d = PoseVector::Zero();
};

struct CalibrationOptions {
  double fit_share = 0.5;   // share of the pairs fitted on; the rest is held out for the report
  uint64_t seed = 0;        // which pairs are held out (a seeded shuffle)
  int min_fit_samples = 8;  // per branch and parameter in the fitting split; fewer is an error
  bool reweight = false;    // let the branch scales change the fusion weights (SigmaCalibration)
  // Fit the network's scale apart where geometry gave no pose (SigmaCalibration::
  // network_scale_without_geometry), each regime on its own pairs; needs min_fit_samples of each.
  bool network_per_regime = false;
  // Which scales are fitted; the others stay 1. The shipped model fits the network's alone on
  // rendered pairs: geometry's sigma is corrected already, and rendered data would tune it away
  // from real images'.
  bool fit_geometric = true, fit_network = true, fit_fused = true;
  // Attribute a constant floor of the errors to the labels (eval/label_spread_fit.h): fitted per
  // parameter beside the geometric scale, every scale fitted beside it, reported and not stored,
  // so the stored sigma covers the error against the truth. For labels known to carry an error
  // of their own (a depth camera's, a reconstruction's); off, a floor is part of the scales.
  bool label_spread = false;
  FusionGateOptions gate;  // the model's consistency gate: the fused scale is fitted on the
                           // fusion as the model reports it

  void Check() const;
};

// The fusion under a calibration: with c.reweight, lambda_g and lambda_d scaled, then fused per
// parameter by FuseWithGate (circular for the angles, under the model's gate); without, fused as
// they are. Then lambda_f scaled by the fused scale where geometry gave a pose, and by the
// network's where it did not (the fused estimate is the network's there).
struct CalibratedFusion {
  PoseVector theta_f, lambda_f, weight_g;
  PoseVector gate_chi2;  // the innovation statistic per parameter (fusion/fusion_gate.h)
  std::array<bool, kNumPoseParams> gate_rejected{};  // the gate rejected the network there
};
CalibratedFusion FuseCalibrated(const CalibrationSample& s, const SigmaCalibration& c,
                                const FusionGateOptions& gate);

// The fused inverse variance as reported under a calibration, with the fusion's weights kept: the
// variance of its weighted mean with sigma_g and sigma_d multiplied by variance_scale_g and
// variance_scale_d (fusion/corrected_fusion.h), then the fused scale where geometry gave a pose.
// Where it gave none (lambda_g taken as 0) that is the network's calibrated variance. Inference
// and FuseCalibrated report lambda_f through this one rule.
PoseVector ReportedFusedInverseVariance(bool geometry_ok, const PoseVector& lambda_g,
                                        const PoseVector& variance_scale_g,
                                        const PoseVector& lambda_d,
                                        const PoseVector& variance_scale_d,
                                        const PoseVector& weight_g, const PoseVector& lambda_f,
                                        const PoseVector& fused_scale);

// The errors of one branch ("geometric", "dnn" or "fused") and their sigma under the calibration
// c (identity scales: the raw sigma), one list per parameter; each sample's estimate is formed
// once. Geometry counts only where it gave a pose, and a parameter only where its lambda is
// positive.
struct ErrorsAndSigmas {
  std::vector<double> error;      // the wrapped error (ThetaDifference), radians
  std::vector<double> inv_sigma;  // sqrt(lambda) = 1 / sigma, 1 / radians
};
using ParameterErrors = std::array<ErrorsAndSigmas, kNumPoseParams>;
ParameterErrors BranchErrors(const std::vector<CalibrationSample>& samples,
                             const std::string& branch, const SigmaCalibration& c,
                             const FusionGateOptions& gate);

// Their z-scores, e / sigma; with a spread of the labels, e / sqrt(sigma^2 + label_sigma^2) (the
// coverage of the error against the truth, the labels' own error taken out).
using ParameterZScores = std::array<std::vector<double>, kNumPoseParams>;
ParameterZScores ZScores(const std::vector<CalibrationSample>& samples, const std::string& branch,
                         const SigmaCalibration& c, const FusionGateOptions& gate,
                         const PoseVector& label_sigma = PoseVector::Zero());

// nullopt with *error when the fitting split has too few samples. The result's report holds, per
// branch and parameter, the share within 1 and 2 sigma and the median z^2 on the held-out split,
// before and after, on all of it and on its pairs where geometry gave no pose.
std::optional<SigmaCalibration> FitSigmaCalibration(const std::vector<CalibrationSample>& samples,
                                                    const CalibrationOptions& options,
                                                    const std::string& source, std::string* error);

}  // namespace uafusion
