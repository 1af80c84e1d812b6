#include "uafusion/train/pose_loss.h"

#include "uafusion/fusion/bayes_fusion.h"
#include "uafusion/net/pose_net.h"

namespace uafusion {

torch::Tensor PoseLoss(const torch::Tensor& theta, const torch::Tensor& theta_gt, double w) {
  const torch::Tensor t = UnitTFromAlphaBeta(theta.slice(1, 0, 2));
  const torch::Tensor t_gt = UnitTFromAlphaBeta(theta_gt.slice(1, 0, 2));
  const torch::Tensor rot = WrapAngle(theta.slice(1, 2, 5) - theta_gt.slice(1, 2, 5));
  return ((t - t_gt).abs().sum(1) + w * rot.abs().sum(1)).mean();
}

torch::Tensor GaussianNll(const torch::Tensor& theta, const torch::Tensor& log_lambda,
                          const torch::Tensor& theta_gt) {
  const torch::Tensor raw = theta - theta_gt;
  const torch::Tensor r = torch::where(CircularParams(theta.options()), WrapAngle(raw), raw);
  return (0.5 * (torch::exp(log_lambda) * r * r - log_lambda)).sum(1).mean();
}

}  // namespace uafusion
