#include "uafusion/net/point_encoders.h"

#include <cmath>

#include "uafusion/net/mlp.h"

namespace uafusion {

namespace nn = torch::nn;

namespace {

// Mean of x [B, N, D] over the valid rows of mask [B, N]; zero where a pair has none.
torch::Tensor MaskedMean(const torch::Tensor& x, const torch::Tensor& mask) {
  const torch::Tensor m = mask.to(x.dtype()).unsqueeze(-1);
  return (x * m).sum(1) / m.sum(1).clamp_min(1.0);
}

}  // namespace

AttentionGnnImpl::AttentionGnnImpl(int in_channels, int dim, int layers, bool attention)
    : dim_(dim), attention_(attention) {
  embed_ = register_module("embed", Mlp({in_channels, dim, dim}));
  q_ = register_module("q", nn::ModuleList());
  k_ = register_module("k", nn::ModuleList());
  v_ = register_module("v", nn::ModuleList());
  update_ = register_module("update", nn::ModuleList());
  for (int l = 0; l < layers; ++l) {
    q_->push_back(nn::Linear(dim, dim));
    k_->push_back(nn::Linear(dim, dim));
    v_->push_back(nn::Linear(dim, dim));
    update_->push_back(Mlp({2 * dim, 2 * dim, dim}));
  }
  out_ = register_module("out", Mlp({dim, dim, dim}));
}

torch::Tensor AttentionGnnImpl::forward(const torch::Tensor& points, const torch::Tensor& mask,
                                        torch::Tensor* attention_out,
                                        torch::Tensor* point_features_out) {
  const int64_t B = points.size(0), N = points.size(1);
  if (N == 0) {
    if (point_features_out) *point_features_out = torch::zeros({B, 0, dim_}, points.options());
    return torch::zeros({B, dim_}, points.options());
  }
  const torch::Tensor valid = mask.to(torch::kBool);
  const torch::Tensor keep = valid.to(points.dtype()).unsqueeze(-1);
  torch::Tensor f = embed_->forward(points) * keep;
  // Keys that are padding get -inf; a pair with no valid key would give NaN, so its row is
  // masked to 0 logits and its message zeroed by `keep` instead.
  const torch::Tensor any = valid.any(1, true).unsqueeze(-1);                     // [B, 1, 1]
  const torch::Tensor key_ok = valid.unsqueeze(1).logical_or(any.logical_not());  // [B, 1, N]
  for (size_t l = 0; l < q_->size(); ++l) {
    const torch::Tensor V = v_[l]->as<nn::Linear>()->forward(f);
    torch::Tensor msg;
    if (attention_) {
      const torch::Tensor Q = q_[l]->as<nn::Linear>()->forward(f);
      const torch::Tensor K = k_[l]->as<nn::Linear>()->forward(f);
      torch::Tensor logits = torch::matmul(Q, K.transpose(1, 2)) / std::sqrt(double(dim_));
      logits = logits.masked_fill(key_ok.logical_not(), -std::numeric_limits<float>::infinity());
      const torch::Tensor a = torch::softmax(logits, -1);
      if (attention_out && l + 1 == q_->size()) *attention_out = a.detach();
      msg = torch::matmul(a, V);
    } else {
      msg = MaskedMean(V, valid).unsqueeze(1).expand({B, N, dim_});
    }
    f = (f + update_[l]->as<nn::Sequential>()->forward(torch::cat({f, msg}, -1))) * keep;
  }
  const torch::Tensor out = out_->forward(f) * keep;
  if (point_features_out) *point_features_out = out;
  return MaskedMean(out, valid);
}

PointNetImpl::PointNetImpl(int in_channels, int dim) : dim_(dim) {
  // Wider per-point layers than the GNN's embedding, for a similar parameter count.
  mlp_ = register_module("mlp", Mlp({in_channels, 2 * dim, 4 * dim, 4 * dim, dim}));
}

torch::Tensor PointNetImpl::forward(const torch::Tensor& points, const torch::Tensor& mask) {
  const int64_t B = points.size(0);
  if (points.size(1) == 0) return torch::zeros({B, dim_}, points.options());
  const torch::Tensor valid = mask.to(torch::kBool).unsqueeze(-1);
  const torch::Tensor f = mlp_->forward(points);
  const torch::Tensor pooled =
      f.masked_fill(valid.logical_not(), -std::numeric_limits<float>::infinity()).amax(1);
  // A pair with no valid point: -inf everywhere; give it zeros.
  return torch::where(valid.any(1), pooled, torch::zeros_like(pooled));
}

}  // namespace uafusion
