#include "uafusion/train/pose_step.h"

#include "uafusion/train/pose_loss.h"

namespace uafusion {

namespace {

// Eq. 10 on what the model reports; the aleatoric ablation trains the network alone on the
// Gaussian negative log-likelihood instead.
torch::Tensor StepLoss(UncertaintyMode mode, const PoseStep& s, const torch::Tensor& theta_gt,
                       double w) {
  if (mode == UncertaintyMode::kAleatoric)
    return GaussianNll(s.net.theta, s.net.log_lambda, theta_gt);
  return PoseLoss(s.theta_output, theta_gt, w);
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
  if (b.theta_gt.defined()) s.loss = StepLoss(c.uncertainty, s, b.theta_gt, w);
  return s;
}

}  // namespace uafusion
