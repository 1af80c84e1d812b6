#include "uafusion/net/pose_net.h"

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
  const int out = c.translation == TranslationOutput::kVector ? 6 : 5;
  pose_head_ =
      register_module("pose_head", nn::Sequential(nn::Linear(features, c.head_hidden), nn::ReLU(),
                                                  nn::Linear(c.head_hidden, c.head_hidden),
                                                  nn::ReLU(), nn::Linear(c.head_hidden, out)));
  const int uncertainty_features = features + (c.geometry_input ? kGeometryFeatures : 0);
  uncertainty_head_ = register_module(
      "uncertainty_head", nn::Sequential(nn::Linear(uncertainty_features, c.head_hidden), nn::ReLU(),
                                         nn::Linear(c.head_hidden, c.head_hidden), nn::ReLU(),
                                         nn::Linear(c.head_hidden, 5)));
  if (c.translation == TranslationOutput::kVector) {
    // Start near forward motion (t = +z) rather than at a random direction.
    torch::NoGradGuard no_grad;
    auto last = pose_head_[4]->as<nn::Linear>();
    last->bias.zero_();
    last->bias[2] = 1.0;
  }
}

PoseNetOutput PoseNetImpl::forward(const PoseNetInput& in, bool want_attention) {
  std::vector<torch::Tensor> feats;
  PoseNetOutput out;
  if (resnet_) feats.push_back(resnet_->forward(in.images));
  if (gnn_)
    feats.push_back(gnn_->forward(in.points, in.mask, want_attention ? &out.attention : nullptr));
  if (pointnet_) feats.push_back(pointnet_->forward(in.points, in.mask));
  const torch::Tensor f = torch::cat(feats, 1);
  const torch::Tensor raw = pose_head_->forward(f);
  torch::Tensor alpha_beta, euler;
  if (config_.translation == TranslationOutput::kVector) {
    const torch::Tensor t = raw.slice(1, 0, 3);
    out.t = t / t.norm(2, 1, true).clamp_min(1e-8);
    alpha_beta = AlphaBetaFromUnitT(out.t);
    euler = raw.slice(1, 3, 6);
  } else {
    alpha_beta = raw.slice(1, 0, 2);
    out.t = UnitTFromAlphaBeta(alpha_beta);
    euler = raw.slice(1, 2, 5);
  }
  out.theta = torch::cat({alpha_beta, euler}, 1);
  // Log inverse variances around a prior of 1/(0.1 rad)^2, so training starts at a sane scale.
  const torch::Tensor fu = config_.geometry_input ? torch::cat({f, in.geometry}, 1) : f;
  out.log_lambda = uncertainty_head_->forward(fu) + std::log(100.0);
  return out;
}

}  // namespace uafusion
