#include "uafusion/fusion/fusion_gate.h"

#include <stdexcept>

#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/util/statistics.h"

namespace uafusion {

std::string ToString(FusionGate g) { return EnumToString(kFusionGateNames, g); }

double FusionGateOptions::Threshold() const {
  return ChiSquareQuantile(probability, mode == FusionGate::kPair ? kNumPoseParams : 1);
}

void FusionGateOptions::Check() const {
  if (!(probability > 0.0 && probability < 1.0))
    throw std::invalid_argument("fusion gate: probability must be in (0, 1)");
}

torch::Tensor InnovationChiSquare(const torch::Tensor& theta_g, const torch::Tensor& log_lambda_g,
                                  const torch::Tensor& theta_d, const torch::Tensor& log_lambda_d) {
  const torch::Tensor raw = theta_d - theta_g;
  const torch::Tensor d = torch::where(CircularParams(theta_g.options()), WrapAngle(raw), raw);
  // log of the joint inverse variance lambda_g lambda_d / (lambda_g + lambda_d), in log space so
  // that decades apart neither overflow nor vanish.
  const torch::Tensor log_joint =
      log_lambda_g + log_lambda_d - torch::logaddexp(log_lambda_g, log_lambda_d);
  return d * d * torch::exp(log_joint);
}

GatedFusion FuseWithGate(const torch::Tensor& theta_g, const torch::Tensor& log_lambda_g,
                         const torch::Tensor& theta_d, const torch::Tensor& log_lambda_d,
                         const FusionGateOptions& gate) {
  gate.Check();
  GatedFusion g;
  g.fused = FusePose(theta_g, log_lambda_g, theta_d, log_lambda_d);
  g.chi2 = InnovationChiSquare(theta_g, log_lambda_g, theta_d, log_lambda_d);
  g.nis = g.chi2.sum(1);
  switch (gate.mode) {
    case FusionGate::kNone:
      g.rejected = torch::zeros_like(g.chi2, g.chi2.options().dtype(torch::kBool));
      return g;
    case FusionGate::kPair:
      g.rejected = (g.nis > gate.Threshold()).unsqueeze(1).expand_as(g.chi2);
      break;
    case FusionGate::kParameter:
      g.rejected = g.chi2 > gate.Threshold();
      break;
  }
  FusedPose& f = g.fused;
  f.theta = torch::where(g.rejected, theta_g, f.theta);
  f.log_lambda = torch::where(g.rejected, log_lambda_g, f.log_lambda);
  f.weight_g = torch::where(g.rejected, torch::ones_like(f.weight_g), f.weight_g);
  return g;
}

}  // namespace uafusion
