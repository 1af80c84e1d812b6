#include "uafusion/train/pose_loss.h"

#include "uafusion/fusion/bayes_fusion.h"
#include "uafusion/net/pose_net.h"
#include "uafusion/net/weighted_eight_point.h"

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

torch::Tensor EightPointLoss(const torch::Tensor& logits, const torch::Tensor& mask,
                             const torch::Tensor& points, const torch::Tensor& essential,
                             const torch::Tensor& theta_gt, double threshold,
                             double essential_weight) {
  const torch::Tensor E_gt = EssentialFromTheta(theta_gt);
  const torch::Tensor m = mask.to(torch::kBool);
  torch::Tensor label, pos, neg;
  {
    torch::NoGradGuard no_grad;
    label = TrueInliers(theta_gt, points, threshold).to(logits.dtype());
    pos = (label > 0.5).logical_and(m).to(logits.dtype());
    neg = (label < 0.5).logical_and(m).to(logits.dtype());
  }
  const torch::Tensor bce = torch::binary_cross_entropy_with_logits(
      logits, label, /*weight=*/{}, /*pos_weight=*/{}, at::Reduction::None);
  const torch::Tensor classification = 0.5 * (bce * pos).sum() / pos.sum().clamp_min(1.0) +
                                       0.5 * (bce * neg).sum() / neg.sum().clamp_min(1.0);
  const torch::Tensor e = essential.flatten(1), e_gt = E_gt.flatten(1);
  const torch::Tensor sq =
      torch::minimum((e - e_gt).pow(2).sum(1), (e + e_gt).pow(2).sum(1)).mean();
  return classification + essential_weight * sq.to(logits.dtype());
}

}  // namespace uafusion
