// A consistency gate on the fusion, the way a Kalman filter gates a measurement whose innovation
// is improbable. Bayes' rule (bayes_fusion.h) trusts both inverse variances; when the network is
// far from geometry beyond what their joint sigma allows, one of them is wrong, and the plain
// fusion would both move the pose towards the wrong one and shrink the reported sigma. The gate
// tests the innovation d = theta_d - theta_g (circular for the angles) under the joint variance
// sigma_g^2 + sigma_d^2 = 1/lambda_g + 1/lambda_d:
//   chi2_k = d_k^2 lambda_g lambda_d / (lambda_g + lambda_d)            (one a parameter)
// and, where the test fails, rejects the network: the fused pose and its inverse variance are
// geometry's (weight_g = 1), so a far-off branch with a small sigma gets no weight and the fused
// sigma grows back to the geometric one instead of shrinking. Where geometry failed (lambda_g = 0)
// chi2 = 0 and the network passes through as before. The gate runs at inference only; training
// keeps the paper's loss on the plain fusion.
#pragma once

#include "uafusion/fusion/bayes_fusion.h"
#include "uafusion/fusion/fusion_gate_options.h"

namespace uafusion {

struct GatedFusion {
  FusedPose fused;        // the gated fusion (the plain one where nothing was rejected)
  torch::Tensor chi2;     // [B, 5] per-parameter innovation statistic
  torch::Tensor nis;      // [B] its sum over the five parameters (normalized innovation squared)
  torch::Tensor rejected; // [B, 5] bool: the network was rejected for this parameter
};

// The per-parameter chi2 of the innovation, [B, 5]; inputs as FusePose's.
torch::Tensor InnovationChiSquare(const torch::Tensor& theta_g, const torch::Tensor& log_lambda_g,
                                  const torch::Tensor& theta_d, const torch::Tensor& log_lambda_d);

// FusePose, then the gate. With mode kNone, rejected is all false and fused is FusePose's.
GatedFusion FuseWithGate(const torch::Tensor& theta_g, const torch::Tensor& log_lambda_g,
                         const torch::Tensor& theta_d, const torch::Tensor& log_lambda_d,
                         const FusionGateOptions& gate);

}  // namespace uafusion
