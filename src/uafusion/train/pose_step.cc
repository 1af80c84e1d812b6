#include "uafusion/train/pose_step.h"

#include "uafusion/train/pose_loss.h"

namespace uafusion {

namespace {

// Eq. 10 on what the model reports; the aleatoric ablation trains the network alone on the
// Gaussian negative log-likelihood instead.
// With the weighted eight-point head, theta_d carries no gradient: the head's own loss trains the
// weights, and Eq. 10 (or the NLL) trains the uncertainty branch alone.
torch::Tensor StepLoss(const NetConfig& c, const PoseStep& s, const PoseBatch& b, double w) {
  torch::Tensor loss = c.uncertainty == UncertaintyMode::kAleatoric
                           ? GaussianNll(s.net.theta, s.net.log_lambda, b.theta_gt)
                           : PoseLoss(s.theta_output, b.theta_gt, w);
  // Both heads: each one's sigma is trained on its own error too, so that the fusion of the two
  // weighs them by what each is worth.
  if (c.pose_solver == PoseSolver::kBoth)
    loss = loss + GaussianNll(s.net.theta_regression, s.net.log_lambda_regression, b.theta_gt) +
           GaussianNll(s.net.theta_eight_point, s.net.log_lambda_eight_point, b.theta_gt);
  // A pose corrected from theta_g reaches the fused loss only through the network's weight, so
  // the correction is trained on its own error too.
  if (c.pose_from_geometry && c.uncertainty != UncertaintyMode::kAleatoric)
    loss = loss + PoseLoss(s.net.theta, b.theta_gt, w);
  if (c.eight_point_head())
    loss = loss + EightPointLoss(s.net.weight_logits, b.input.mask, b.input.points, s.net.essential,
                                 b.theta_gt, c.inlier_threshold, c.essential_loss_weight);
  return loss;
}

// The fusion of the network with geometry: the plain one while training, gated at inference.
void Fuse(PoseNet& net, const PoseBatch& b, const torch::Tensor& theta_d,
          const torch::Tensor& log_lambda_d, PoseStep* s) {
  FusionGateOptions gate = net->config().gate;
  if (net->is_training()) gate.mode = FusionGate::kNone;
  GatedFusion g = FuseWithGate(b.theta_g, b.log_lambda_g, theta_d, log_lambda_d, gate);
  s->fused = g.fused;
  s->gate_chi2 = g.chi2;
  s->gate_rejected = g.rejected;
  s->theta_output = s->fused.theta;
}

}  // namespace

PoseStep RunPoseStep(PoseNet& net, const PoseBatch& b, double w, bool want_attention) {
  const NetConfig& c = net->config();
  PoseStep s;
  s.net = net->forward(b.input, want_attention);
  if (c.uncertainty == UncertaintyMode::kMedian) {
    const auto& m = c.median_log_lambda;
    s.net.log_lambda =
        torch::tensor({m[0], m[1], m[2], m[3], m[4]}, torch::kFloat32).expand_as(s.net.theta);
  }
  switch (c.uncertainty) {
    case UncertaintyMode::kFused:
    case UncertaintyMode::kMedian:
      Fuse(net, b, s.net.theta, s.net.log_lambda, &s);
      break;
    case UncertaintyMode::kAleatoric:
      // Trained on the network alone; fused with geometry only at inference.
      Fuse(net, b, s.net.theta.detach(), s.net.log_lambda.detach(), &s);
      break;
    case UncertaintyMode::kNone:
      s.fused = FusedPose{s.net.theta, s.net.log_lambda, torch::zeros_like(s.net.theta)};
      s.theta_output = s.net.theta;
      break;
  }
  if (b.theta_gt.defined()) s.loss = StepLoss(c, s, b, w);
  return s;
}

void FuseStepWith(PoseNet& net, const PoseBatch& b, PoseStep* s) {
  if (net->config().uncertainty == UncertaintyMode::kNone) return;
  Fuse(net, b, s->net.theta.detach(), s->net.log_lambda.detach(), s);
  s->loss = torch::Tensor();
}

}  // namespace uafusion
