// From network inputs (pipeline/network_input.h: a solved pair at inference, a training-cache
// row in training) to tensors: the two images resized to the network's input and normalized, up
// to max_points correspondences (a seeded random subset in training, an evenly spaced one at
// evaluation) padded with a mask, the geometric pose and, for cache rows, the true pose.
#pragma once

#include <torch/torch.h>

#include <random>
#include <vector>

#include "uafusion/data/training_cache.h"
#include "uafusion/net/net_config.h"
#include "uafusion/net/pose_net.h"
#include "uafusion/pipeline/network_input.h"

namespace uafusion {

struct PoseBatch {
  PoseNetInput input;
  torch::Tensor theta_g;       // [B, 5]
  torch::Tensor log_lambda_g;  // [B, 5], kLogZero where geometry failed
  torch::Tensor theta_gt;      // [B, 5]; undefined without ground truth (inference)
  torch::Tensor geometry_ok;   // [B] bool
};

// subset_seeds: one seed a pair for its random subset of correspondences (so a pair's draw does
// not depend on its batch); nullptr for the deterministic, evenly spaced subset. theta_gt stays
// undefined.
PoseBatch MakePoseBatch(const std::vector<const NetworkInput*>& inputs, const NetConfig& config,
                        const std::vector<uint64_t>* subset_seeds);
// Cache rows: the batch of their network inputs, with their theta_gt for the loss.
PoseBatch MakePoseBatch(const std::vector<CachedPair>& pairs, const NetConfig& config,
                        const std::vector<uint64_t>* subset_seeds);

// The pair's correspondences as [n, C] rows (n <= max_points), for tests and the attention plot.
std::vector<int> SelectPoints(int available, int max_points, std::mt19937_64* rng);

}  // namespace uafusion
