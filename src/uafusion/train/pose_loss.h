// Training losses on a pose vector theta = (alpha, beta, yaw, pitch, roll) [B, 5].
#pragma once

#include <torch/torch.h>

namespace uafusion {

// The paper's Eq. 10, averaged over the batch:
//   |t(alpha, beta) - t*|_1 + w |theta_R - theta_R*'|_1,
// with theta_R* replaced by its circular nearest neighbour to theta_R (the wrapped difference).
torch::Tensor PoseLoss(const torch::Tensor& theta, const torch::Tensor& theta_gt, double w = 1.0);

// The "Aleatoric Uncertainty" ablation: the Gaussian negative log-likelihood of theta_gt under
// N(theta, 1 / lambda) per parameter, 0.5 (lambda r^2 - log lambda), r wrapped for the angles.
torch::Tensor GaussianNll(const torch::Tensor& theta, const torch::Tensor& log_lambda,
                          const torch::Tensor& theta_gt);

// The weighted eight-point head's loss (NetConfig::pose_solver; after Yi et al. 2018), averaged
// over the batch: the binary cross-entropy of each correspondence's weight logit against whether
// it fits the true pose (Sampson distance under theta_gt's E below `threshold`), positives and
// negatives weighed equally, plus essential_weight * min(|e - e*|^2, |e + e*|^2) of the unit
// essential matrices (their sign is arbitrary). logits, mask [B, N]; points [B, N, >=4];
// essential [B, 3, 3].
torch::Tensor EightPointLoss(const torch::Tensor& logits, const torch::Tensor& mask,
                             const torch::Tensor& points, const torch::Tensor& essential,
                             const torch::Tensor& theta_gt, double threshold,
                             double essential_weight);

}  // namespace uafusion
