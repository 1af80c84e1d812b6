#include "uafusion/fusion/bayes_fusion.h"

#include <cmath>

namespace uafusion {

torch::Tensor LogInverseVariance(const torch::Tensor& lambda) {
  return torch::where(lambda > 0, torch::log(lambda.clamp_min(1e-300)),
                      torch::full_like(lambda, kLogZero))
      .clamp_min(kLogZero);
}

torch::Tensor WrapAngle(const torch::Tensor& x) {
  // x - 2 pi ceil((x - pi) / 2 pi) lies in (-pi, pi]; ceil is piecewise constant (gradient 1).
  return x - 2.0 * M_PI * torch::ceil((x - M_PI) / (2.0 * M_PI)).detach();
}

torch::Tensor CircularParams(const torch::TensorOptions& options) {
  return torch::tensor({0, 1, 1, 1, 1}, options.dtype(torch::kBool));
}

FusedPose FusePose(const torch::Tensor& theta_g, const torch::Tensor& log_lambda_g,
                   const torch::Tensor& theta_d, const torch::Tensor& log_lambda_d) {
  const torch::Tensor circular = CircularParams(theta_g.options());
  const torch::Tensor raw = theta_g - theta_d;
  // theta_g's circular nearest neighbour to theta_d, as an offset from theta_d.
  const torch::Tensor diff = torch::where(circular, WrapAngle(raw), raw);
  FusedPose f;
  f.weight_g = torch::sigmoid(log_lambda_g - log_lambda_d);
  const torch::Tensor theta = theta_d + f.weight_g * diff;
  f.theta = torch::where(circular, WrapAngle(theta), theta);
  f.log_lambda = torch::logaddexp(log_lambda_g, log_lambda_d);
  return f;
}

}  // namespace uafusion
