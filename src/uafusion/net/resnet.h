// ResNet-18/34 (BasicBlock) over the two images stacked as 6 channels, as in the paper's Fig. 3.
// The width (channels of the first stage) is configurable so that the shipped model stays small;
// 64 is the standard network. GroupNorm stands in for BatchNorm: with the small batches of CPU
// training it is stabler, it behaves the same in training and evaluation, and it makes a batch
// split over processes (train/distributed.h) compute exactly what one process would.
#pragma once

#include <torch/torch.h>

namespace uafusion {

class BasicBlockImpl : public torch::nn::Module {
 public:
  BasicBlockImpl(int in, int out, int stride);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Conv2d conv1_{nullptr}, conv2_{nullptr}, down_{nullptr};
  torch::nn::GroupNorm bn1_{nullptr}, bn2_{nullptr}, down_bn_{nullptr};
};
TORCH_MODULE(BasicBlock);

class ResNetImpl : public torch::nn::Module {
 public:
  ResNetImpl(int in_channels, int depth, int width);
  // x: [B, in_channels, H, W] -> [B, feature_size()] after global average pooling.
  torch::Tensor forward(const torch::Tensor& x);
  int feature_size() const { return 8 * width_; }

 private:
  int width_;
  torch::nn::Conv2d stem_{nullptr};
  torch::nn::GroupNorm stem_bn_{nullptr};
  torch::nn::Sequential stages_{nullptr};
};
TORCH_MODULE(ResNet);

}  // namespace uafusion
