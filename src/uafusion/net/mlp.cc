#include "uafusion/net/mlp.h"

#include <stdexcept>

namespace uafusion {

namespace nn = torch::nn;

nn::Sequential Mlp(const std::vector<int>& sizes, LayerInitOrder order) {
  if (sizes.size() < 2) throw std::invalid_argument("Mlp: at least an input and an output size");
  const size_t n = sizes.size() - 1;  // Linear layers
  std::vector<nn::Linear> layers(n, nn::Linear(nullptr));
  for (size_t j = 0; j < n; ++j) {
    const size_t i = order == LayerInitOrder::kFirstToLast ? j : n - 1 - j;
    layers[i] = nn::Linear(sizes[i], sizes[i + 1]);
  }
  nn::Sequential s;
  for (size_t i = 0; i < n; ++i) {
    s->push_back(layers[i]);
    if (i + 1 < n) s->push_back(nn::ReLU());
  }
  return s;
}

}  // namespace uafusion
