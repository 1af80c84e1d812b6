#include "uafusion/net/mlp.h"

#include <gtest/gtest.h>

#include <map>
#include <string>

namespace uafusion {
namespace {

namespace nn = torch::nn;

std::map<std::string, torch::Tensor> Parameters(const nn::Sequential& s) {
  std::map<std::string, torch::Tensor> out;
  for (const auto& p : s->named_parameters()) out[p.key()] = p.value();
  return out;
}

// Stored models name their parameters by position ("2.weight"), so the order of initialization
// must not change the names or the shapes.
TEST(Mlp, NamesAndShapesDoNotDependOnTheInitializationOrder) {
  for (const LayerInitOrder order : {LayerInitOrder::kFirstToLast, LayerInitOrder::kLastToFirst}) {
    nn::Sequential s = Mlp({4, 8, 6, 3}, order);
    ASSERT_EQ(s->size(), 5u);  // Linear, ReLU, Linear, ReLU, Linear
    const auto p = Parameters(s);
    ASSERT_EQ(p.size(), 6u);
    EXPECT_EQ(p.at("0.weight").sizes(), torch::IntArrayRef({8, 4}));
    EXPECT_EQ(p.at("2.weight").sizes(), torch::IntArrayRef({6, 8}));
    EXPECT_EQ(p.at("4.weight").sizes(), torch::IntArrayRef({3, 6}));
    EXPECT_EQ(p.at("4.bias").sizes(), torch::IntArrayRef({3}));
    EXPECT_EQ(s->forward(torch::zeros({5, 4})).sizes(), torch::IntArrayRef({5, 3}));
  }
}

// The first layer built draws the seed's first numbers: the layer a lone Linear of its size gets
// right after the same seed.
TEST(Mlp, TheLayerBuiltFirstDrawsTheSeedsFirstNumbers) {
  torch::manual_seed(7);
  const auto first = Parameters(Mlp({4, 8, 3}, LayerInitOrder::kFirstToLast));
  torch::manual_seed(7);
  const auto last = Parameters(Mlp({4, 8, 3}, LayerInitOrder::kLastToFirst));
  torch::manual_seed(7);
  const nn::Linear lone_first(4, 8);
  torch::manual_seed(7);
  const nn::Linear lone_last(8, 3);
  EXPECT_TRUE(torch::equal(first.at("0.weight"), lone_first->weight));
  EXPECT_TRUE(torch::equal(last.at("2.weight"), lone_last->weight));
  EXPECT_FALSE(torch::equal(first.at("0.weight"), last.at("0.weight")));
  // Seeded: the same order twice is the same network.
  torch::manual_seed(7);
  EXPECT_TRUE(torch::equal(Parameters(Mlp({4, 8, 3}, LayerInitOrder::kLastToFirst)).at("0.weight"),
                           last.at("0.weight")));
}

TEST(Mlp, FewerThanTwoSizesThrow) {
  EXPECT_THROW(Mlp({4}), std::invalid_argument);
  EXPECT_THROW(Mlp({}), std::invalid_argument);
}

}  // namespace
}  // namespace uafusion
