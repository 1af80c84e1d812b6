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

}  // namespace uafusion
