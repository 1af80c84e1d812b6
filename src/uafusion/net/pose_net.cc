#include "uafusion/net/pose_net.h"

#include "uafusion/fusion/bayes_fusion.h"
#include "uafusion/net/mlp.h"
#include "uafusion/net/weighted_eight_point.h"

namespace uafusion {

namespace nn = torch::nn;

torch::Tensor AlphaBetaFromUnitT(const torch::Tensor& t) {
  const torch::Tensor ty = t.select(-1, 1), tz = t.select(-1, 2);
  const torch::Tensor yz = torch::sqrt(ty * ty + tz * tz + 1e-12);
  return torch::stack({torch::atan2(yz, t.select(-1, 0)), torch::atan2(tz, ty)}, -1);
}

torch::Tensor UnitTFromAlphaBeta(const torch::Tensor& ab) {
  const torch::Tensor a = ab.select(-1, 0), b = ab.select(-1, 1);
  return torch::stack({torch::cos(a), torch::sin(a) * torch::cos(b), torch::sin(a) * torch::sin(b)},
                      -1);
}

// The heads' seeded initialization, last layer first (net/mlp.h says why).
constexpr LayerInitOrder kHeadInit = LayerInitOrder::kLastToFirst;

PoseNetImpl::PoseNetImpl(const NetConfig& c) : config_(c) {
  c.Check();
  int features = 0;
  if (c.use_resnet) {
    resnet_ = register_module("resnet", ResNet(6, c.resnet_depth, c.resnet_width));
    features += resnet_->feature_size();
  }
  switch (c.point_encoder) {
    case PointEncoder::kAttentionGnn:
    case PointEncoder::kMeanGnn:
      gnn_ = register_module("gnn", AttentionGnn(c.point_channels(), c.gnn_dim, c.gnn_layers,
                                                 c.point_encoder == PointEncoder::kAttentionGnn));
      features += gnn_->feature_size();
      break;
    case PointEncoder::kPointNet:
      pointnet_ = register_module("pointnet", PointNet(c.point_channels(), c.gnn_dim));
      features += pointnet_->feature_size();
      break;
    case PointEncoder::kNone:
      break;
  }
  if (c.eight_point_head()) {
    // Each correspondence's own features beside the pair's pooled ones (its context).
    weight_head_ =
        register_module("weight_head", Mlp({c.gnn_dim + features, c.head_hidden, 1}, kHeadInit));
  }
  if (c.regression_head()) {
    const int out = c.translation == TranslationOutput::kVector ? 6 : 5;
    pose_head_ =
        register_module("pose_head", Mlp({features, c.head_hidden, c.head_hidden, out}, kHeadInit));
  }
  const int uncertainty_features = features + (c.geometry_input ? kGeometryFeatures : 0) +
                                   (weight_head_ ? kEightPointFeatures : 0);
  // Five log inverse variances, or ten with both heads (the regression's, then the fit's).
  const int uncertainty_outputs = pose_head_ && weight_head_ ? 10 : 5;
  uncertainty_head_ = register_module(
      "uncertainty_head",
      Mlp({uncertainty_features, c.head_hidden, c.head_hidden, uncertainty_outputs}, kHeadInit));
  if (pose_head_ && c.translation == TranslationOutput::kVector) {
    // Start near forward motion (t = +z) rather than at a random direction.
    torch::NoGradGuard no_grad;
    auto last = pose_head_[4]->as<nn::Linear>();
    last->bias.zero_();
    last->bias[2] = 1.0;
  }
  // Built last, so that the other modules draw the same seeded initialization as without it.
  if (c.pose_from_geometry) {
    correction_head_ = register_module(
        "correction_head",
        Mlp({features + kGeometricPoseFeatures + (c.geometry_input ? kGeometryFeatures : 0),
             c.head_hidden, c.head_hidden, 6},
            kHeadInit));
    // A zero step at first: the branch starts as theta_g itself and learns what to change.
    torch::NoGradGuard no_grad;
    auto last = correction_head_[4]->as<nn::Linear>();
    last->weight.zero_();
    last->bias.zero_();
  }
}

PoseNetOutput PoseNetImpl::forward(const PoseNetInput& in, bool want_attention) {
  std::vector<torch::Tensor> feats;
  PoseNetOutput out;
  torch::Tensor point_features;
  if (resnet_) feats.push_back(resnet_->forward(in.images));
  if (gnn_)
    feats.push_back(gnn_->forward(in.points, in.mask, want_attention ? &out.attention : nullptr,
                                  weight_head_ ? &point_features : nullptr));
  if (pointnet_) feats.push_back(pointnet_->forward(in.points, in.mask));
  const torch::Tensor f = torch::cat(feats, 1);
  if (weight_head_) SolveEightPoint(in, f, point_features, &out);
  const torch::Tensor theta_8 = out.theta;
  if (pose_head_) RegressPose(f, &out);
  if (correction_head_) CorrectGeometricPose(in, f, &out);
  // Log inverse variances around a prior of 1/(0.1 rad)^2, so training starts at a sane scale.
  std::vector<torch::Tensor> fu = {f};
  if (config_.geometry_input) fu.push_back(in.geometry);
  if (weight_head_) fu.push_back(out.solver_features);
  const torch::Tensor log_lambda = uncertainty_head_->forward(torch::cat(fu, 1)) + std::log(100.0);
  if (pose_head_ && weight_head_)
    FuseHeads(theta_8, log_lambda, &out);
  else
    out.log_lambda = log_lambda;
  return out;
}

void PoseNetImpl::FuseHeads(const torch::Tensor& theta_8, const torch::Tensor& log_lambda,
                            PoseNetOutput* out) const {
  out->theta_regression = out->theta;
  out->log_lambda_regression = log_lambda.slice(1, 0, 5);
  out->theta_eight_point = theta_8;
  out->log_lambda_eight_point = log_lambda.slice(1, 5, 10);
  // The same circular Bayes fusion as with geometry: the fit in the measurement's place, whose
  // angles are moved to their nearest circular neighbour of the regression's.
  const FusedPose fused = FusePose(theta_8, out->log_lambda_eight_point, out->theta_regression,
                                   out->log_lambda_regression);
  out->theta = fused.theta;
  out->log_lambda = fused.log_lambda;
  out->t = UnitTFromAlphaBeta(fused.theta.slice(1, 0, 2));
}

void PoseNetImpl::RegressPose(const torch::Tensor& f, PoseNetOutput* out) {
  const torch::Tensor raw = pose_head_->forward(f);
  torch::Tensor alpha_beta, euler;
  if (config_.translation == TranslationOutput::kVector) {
    const torch::Tensor t = raw.slice(1, 0, 3);
    out->t = t / t.norm(2, 1, true).clamp_min(1e-8);
    alpha_beta = AlphaBetaFromUnitT(out->t);
    euler = raw.slice(1, 3, 6);
  } else {
    alpha_beta = raw.slice(1, 0, 2);
    out->t = UnitTFromAlphaBeta(alpha_beta);
    euler = raw.slice(1, 2, 5);
  }
  out->theta = torch::cat({alpha_beta, euler}, 1);
}

void PoseNetImpl::CorrectGeometricPose(const PoseNetInput& in, const torch::Tensor& f,
                                       PoseNetOutput* out) {
  const torch::Tensor& g = in.geometric_pose;
  std::vector<torch::Tensor> fc = {f, g};
  if (config_.geometry_input) fc.push_back(in.geometry);
  const torch::Tensor step = correction_head_->forward(torch::cat(fc, 1));
  torch::Tensor t = g.slice(1, 0, 3) + step.slice(1, 0, 3);
  t = t / t.norm(2, 1, true).clamp_min(1e-8);
  const torch::Tensor euler = g.slice(1, 3, 6) + step.slice(1, 3, 6);
  const torch::Tensor used = g.select(1, 6).gt(0.5).unsqueeze(1);
  out->t = torch::where(used, t, out->t);
  out->theta = torch::where(used, torch::cat({AlphaBetaFromUnitT(t), euler}, 1), out->theta);
}

void PoseNetImpl::SolveEightPoint(const PoseNetInput& in, const torch::Tensor& f,
                                  const torch::Tensor& point_features, PoseNetOutput* out) {
  const int64_t B = in.points.size(0), N = in.points.size(1);
  const torch::Tensor context = f.unsqueeze(1).expand({B, N, f.size(1)});
  out->weight_logits = weight_head_->forward(torch::cat({point_features, context}, -1)).squeeze(-1);
  const torch::Tensor mask = in.mask.to(torch::kBool);
  const torch::Tensor w = torch::sigmoid(out->weight_logits) * mask.to(f.dtype());
  out->essential = WeightedEightPoint(in.points, w, mask);
  // The pose is read off E without a gradient (the SVD of an essential matrix has two equal
  // singular values, where its derivative does not exist); E itself is trained (pose_loss.h).
  const EssentialPose pose = DecomposeEssential(out->essential, in.points, w);
  out->t = pose.t.to(f.dtype());
  out->theta = ThetaFromRotationTranslation(pose.R, pose.t).to(f.dtype());
  // How much support the solution has and how well it fits it, for the uncertainty branch.
  torch::NoGradGuard no_grad;
  const torch::Tensor wd = w.to(torch::kFloat64);
  const torch::Tensor support = wd.sum(1);
  const torch::Tensor fit =
      (wd * SampsonSquared(out->essential, in.points)).sum(1) / support.clamp_min(1e-9);
  out->solver_features =
      torch::stack({torch::log1p(support) / 5.0, torch::log(fit + 1e-12) / 10.0}, 1).to(f.dtype());
}

}  // namespace uafusion
