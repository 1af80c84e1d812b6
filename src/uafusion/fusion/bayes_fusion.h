// Probabilistic fusion of the geometric and the network pose, per parameter (the paper's Eq. 4-5):
//   theta_f = (lambda_g theta_g + lambda_d theta_d) / (lambda_g + lambda_d),
//   lambda_f = lambda_g + lambda_d,
// computed in log space: the weight of geometry is sigmoid(log lambda_g - log lambda_d) and
// log lambda_f = logaddexp(log lambda_g, log lambda_d), so inverse variances many decades apart
// neither overflow nor lose the smaller one. Circular fusion (Sec. 3.3): for beta, yaw, pitch and
// roll, theta_g is first replaced by its circular nearest neighbour to theta_d; the fused angle is
// wrapped back to (-pi, pi]. alpha, in [0, pi], is not circular. Where geometry failed,
// lambda_g = 0 (log = kLogZero) and the network's pose passes through. The same code serves
// training (autograd) and inference.
#pragma once

#include <torch/torch.h>

namespace uafusion {

// log of an inverse variance of 0: finite, so that differences never give NaN, and far below any
// real one (e^-100).
inline constexpr double kLogZero = -100.0;

// log(lambda) with lambda <= 0 mapped to kLogZero.
torch::Tensor LogInverseVariance(const torch::Tensor& lambda);
// x wrapped to (-pi, pi], with gradient 1.
torch::Tensor WrapAngle(const torch::Tensor& x);
// A [5] bool mask of the circular parameters (beta, yaw, pitch, roll).
torch::Tensor CircularParams(const torch::TensorOptions& options);

struct FusedPose {
  torch::Tensor theta;       // [B, 5]
  torch::Tensor log_lambda;  // [B, 5]
  torch::Tensor weight_g;    // [B, 5] share of the geometry in each fused parameter
};

// All inputs [B, 5]: theta in radians, log inverse variances.
FusedPose FusePose(const torch::Tensor& theta_g, const torch::Tensor& log_lambda_g,
                   const torch::Tensor& theta_d, const torch::Tensor& log_lambda_d);

}  // namespace uafusion
