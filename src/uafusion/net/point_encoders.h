// Encoders of a padded batch of correspondences, [B, N, C] with a validity mask [B, N]:
//   AttentionGnn  the paper's self-attention GNN (Sec. 3.2, Eq. 6-7): an MLP embeds each
//                 correspondence to d, then L layers of f <- f + MLP([f, softmax(Q K^T / sqrt(d))
//                 V]) over the valid correspondences, an output MLP, and masked average pooling;
//                 with attention off ("w/o Attention") the message is the mean of V instead.
//   PointNet      a shared per-point MLP and masked max pooling (the PointNet ablation).
// Padding is exact: masked keys get no weight and masked rows are left out of the pooling, so a
// pair's output does not depend on how much the batch pads it. A pair with no correspondences
// gives a zero feature (the explicit empty path), never NaN.
#pragma once

#include <torch/torch.h>

namespace uafusion {

class AttentionGnnImpl : public torch::nn::Module {
 public:
  AttentionGnnImpl(int in_channels, int dim, int layers, bool attention);
  // points [B, N, C], mask [B, N] (bool) -> [B, dim]. *attention_out, when given, receives the
  // last layer's attention weights [B, N, N] (the paper's Fig. 8); *point_features_out the output
  // MLP's features of each correspondence before the pooling, [B, N, dim], zero where masked.
  torch::Tensor forward(const torch::Tensor& points, const torch::Tensor& mask,
                        torch::Tensor* attention_out = nullptr,
                        torch::Tensor* point_features_out = nullptr);
  int feature_size() const { return dim_; }

 private:
  int dim_;
  bool attention_;
  torch::nn::Sequential embed_{nullptr}, out_{nullptr};
  torch::nn::ModuleList q_{nullptr}, k_{nullptr}, v_{nullptr}, update_{nullptr};
};
TORCH_MODULE(AttentionGnn);

class PointNetImpl : public torch::nn::Module {
 public:
  PointNetImpl(int in_channels, int dim);
  torch::Tensor forward(const torch::Tensor& points, const torch::Tensor& mask);
  int feature_size() const { return dim_; }

 private:
  int dim_;
  torch::nn::Sequential mlp_{nullptr};
};
TORCH_MODULE(PointNet);

}  // namespace uafusion
