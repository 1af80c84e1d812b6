#include "uafusion/net/resnet.h"

#include <algorithm>
#include <stdexcept>

namespace uafusion {

namespace nn = torch::nn;

namespace {
nn::GroupNorm Norm(int channels) { return nn::GroupNorm(std::min(8, channels / 2), channels); }
}  // namespace

BasicBlockImpl::BasicBlockImpl(int in, int out, int stride) {
  conv1_ = register_module(
      "conv1", nn::Conv2d(nn::Conv2dOptions(in, out, 3).stride(stride).padding(1).bias(false)));
  bn1_ = register_module("bn1", Norm(out));
  conv2_ =
      register_module("conv2", nn::Conv2d(nn::Conv2dOptions(out, out, 3).padding(1).bias(false)));
  bn2_ = register_module("bn2", Norm(out));
  if (stride != 1 || in != out) {
    down_ = register_module("down",
                            nn::Conv2d(nn::Conv2dOptions(in, out, 1).stride(stride).bias(false)));
    down_bn_ = register_module("down_bn", Norm(out));
  }
}

torch::Tensor BasicBlockImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = torch::relu(bn1_(conv1_(x)));
  y = bn2_(conv2_(y));
  return torch::relu(y + (down_ ? down_bn_(down_(x)) : x));
}

ResNetImpl::ResNetImpl(int in_channels, int depth, int width) : width_(width) {
  if (depth != 18 && depth != 34) throw std::invalid_argument("ResNet: depth 18 or 34");
  const int blocks18[4] = {2, 2, 2, 2}, blocks34[4] = {3, 4, 6, 3};
  const int* blocks = depth == 18 ? blocks18 : blocks34;
  stem_ = register_module(
      "stem",
      nn::Conv2d(nn::Conv2dOptions(in_channels, width, 7).stride(2).padding(3).bias(false)));
  stem_bn_ = register_module("stem_bn", Norm(width));
  stages_ = nn::Sequential();
  int in = width;
  for (int s = 0; s < 4; ++s) {
    const int out = width << s;
    for (int b = 0; b < blocks[s]; ++b) {
      stages_->push_back(BasicBlock(in, out, b == 0 && s > 0 ? 2 : 1));
      in = out;
    }
  }
  register_module("stages", stages_);
}

torch::Tensor ResNetImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = torch::relu(stem_bn_(stem_(x)));
  y = torch::max_pool2d(y, 3, 2, 1);
  y = stages_->forward(y);
  return y.mean({2, 3});
}

}  // namespace uafusion
