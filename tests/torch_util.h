// Small training caches and networks for the LibTorch tests.
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <torch/torch.h>

#include "uafusion/data/training_cache.h"
#include "uafusion/net/net_config.h"

namespace uafusion::testing {

// Flips one bit inside the stored bytes of net's largest parameter in the LibTorch archive at
// path (stored raw, uncompressed); false when those bytes are not found in the file.
inline bool FlipBitOfStoredParameter(const std::filesystem::path& path,
                                     torch::nn::Module& net, size_t byte) {
  torch::Tensor largest;
  for (const auto& p : net.named_parameters())
    if (!largest.defined() || p.value().numel() > largest.numel()) largest = p.value();
  const torch::Tensor c = largest.detach().contiguous();
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const size_t at = bytes.find(std::string(static_cast<const char*>(c.data_ptr()), 64));
  if (at == std::string::npos) return false;
  bytes[at + byte % 64] ^= 0x04;
  std::ofstream(path, std::ios::binary) << bytes;
  return true;
}

// A network small enough to train in a test.
inline NetConfig TinyNet() {
  NetConfig c;
  c.image_width = 32;
  c.image_height = 32;
  c.resnet_width = 4;
  c.gnn_dim = 16;
  c.gnn_layers = 2;
  c.head_hidden = 32;
  c.max_points = 24;
  return c;
}

// Pair i: its own noise images, a seeded pose, 10 + (i % 7) correspondences; geometry fails on
// every third pair (lambda_g = 0), elsewhere it is off by 0.05 rad with lambda_g = 400.
inline CachedPair SyntheticCachedPair(int i, int size = 32) {
  std::mt19937_64 rng(1000 + i);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  CachedPair p;
  p.index = i;
  p.image0 = "a" + std::to_string(i);
  p.image1 = "b" + std::to_string(i);
  cv::RNG cv_rng(77 + i);
  p.net_image0 = cv::Mat(size, size, CV_8UC3);
  p.net_image1 = cv::Mat(size, size, CV_8UC3);
  cv_rng.fill(p.net_image0, cv::RNG::UNIFORM, 0, 256);
  cv_rng.fill(p.net_image1, cv::RNG::UNIFORM, 0, 256);
  p.theta_gt << 1.2 + 0.4 * u(rng), 1.0 + 0.5 * u(rng), 0.2 * u(rng), 0.1 * u(rng), 0.1 * u(rng);
  p.status = i % 3 == 0 ? GeometricStatus::kRansacFailed : GeometricStatus::kSuccess;
  if (p.geometry_ok()) {
    for (int j = 0; j < 5; ++j) p.theta_g[j] = p.theta_gt[j] + 0.05 * u(rng);
    p.lambda_g.setConstant(400.0);
  }
  p.camera0 = p.camera1 = p.net_camera0 = p.net_camera1 = Camera{30, 30, 15.5, 15.5};
  const int n = 10 + i % 7;
  for (int k = 0; k < n; ++k) {
    const float x = u(rng), y = u(rng);
    p.px.emplace_back(x, y, x, y);
    p.normalized.emplace_back(x, y, x + 0.1f * float(p.theta_gt[2]), y);
    p.inlier.push_back(k % 2);
    p.score.push_back(1.0f);
  }
  return p;
}

inline std::string WriteSyntheticCache(const std::filesystem::path& path, int pairs,
                                       int first = 0) {
  std::string err;
  auto w = TrainingCacheWriter::Create(path.string(), 32, 32, "test", 0, &err);
  for (int i = first; i < first + pairs; ++i) w->Append(SyntheticCachedPair(i));
  w->Close();
  return path.string();
}

}  // namespace uafusion::testing
