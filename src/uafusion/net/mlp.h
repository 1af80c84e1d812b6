// A multilayer perceptron: Linear layers between the given sizes, a ReLU between each two.
#pragma once

#include <torch/torch.h>

#include <vector>

namespace uafusion {

// Which layer is built first, and so draws its seeded initialization (torch::manual_seed) first.
// The heads of PoseNet were written as one call, nn::Sequential(nn::Linear(...), nn::ReLU(),
// ...), whose arguments GCC built last to first and clang first to last (C++ leaves the order
// unspecified; util/random.h), so one seed gave two networks. They are built last layer first,
// as GCC did, so that the shipped model's recipe and every seeded training result stay as they
// were; the encoders' MLPs were always built first layer first.
enum class LayerInitOrder { kFirstToLast, kLastToFirst };

// sizes {in, hidden..., out}: at least two. Layer k of the Sequential is child "2k" (ReLU "2k+1"),
// whatever the order of initialization, so the stored parameter names do not depend on it.
torch::nn::Sequential Mlp(const std::vector<int>& sizes,
                          LayerInitOrder order = LayerInitOrder::kFirstToLast);

}  // namespace uafusion
