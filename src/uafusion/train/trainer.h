// `uafusion train`: Adam with a cosine learning-rate schedule on the training cache, streamed a
// batch at a time; validation each epoch, the best epoch's model kept; checkpoints written
// atomically at each epoch's end, from which --resume continues exactly (each epoch's order and
// point subsets are pure functions of the seed and the epoch, and nothing else draws randomness).
#pragma once

#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "uafusion/net/net_config.h"
#include "uafusion/net/pose_net.h"

namespace uafusion {

struct TrainOptions {
  std::string train_cache;       // from uafusion prepare
  std::string val_cache;         // held-out pairs (by scene); empty: no validation
  std::string out_dir;           // checkpoint.pt, model.pt (the best epoch), log.jsonl
  NetConfig net;                 // architecture and ablation switches
  int epochs = 20;               // passes over the training cache
  int batch_size = 16;           // pairs per optimizer step (the global batch)
  double lr = 1e-3;              // Adam's initial learning rate
  double lr_final_ratio = 0.05;  // the cosine schedule ends at lr * this
  double weight_decay = 0.0;     // Adam's L2 penalty
  double rotation_weight = 1.0;  // w in Eq. 10
  double grad_clip = 0.0;        // the gradient's global norm is clipped to this (0: no clip); a
                                 // step whose gradient is not finite is skipped either way (the
                                 // eight-point head's eigenvector derivative can blow up on a
                                 // degenerate batch)
  uint64_t seed = 0;             // initial weights, shuffling, point subsets
  int threads = 2;               // LibTorch intra-op threads
  int max_train_pairs = 0;       // use only the first this many cache rows (0: all)
  int stop_after_epochs = 0;     // stop (as if killed) after this many epochs of this run (0: no)
  bool resume = false;           // continue from out_dir/checkpoint.pt
  std::string init_model;        // start from this model's weights (fine-tuning; its network
                                 // config must equal `net` but for the gate and the training-only
                                 // inlier_dropout, inlier_threshold, essential_loss_weight);
                                 // empty: seeded init

  void Check() const;  // throws std::invalid_argument
};

struct EpochResult {
  int epoch = 0;
  double lr = 0.0;
  double train_loss = 0.0;
  double val_loss = 0.0;                                     // NaN without validation
  double val_err_t_g = 0, val_err_t_d = 0, val_err_t_f = 0;  // mean translation errors, degrees
  double val_err_R_g = 0, val_err_R_d = 0, val_err_R_f = 0;  // mean rotation errors, degrees
  double seconds = 0.0;
  double pairs_per_second = 0.0;
  bool best = false;
  nlohmann::json ToJson() const;  // non-finite numbers as null
  // The inverse of ToJson (null: NaN). Throws nlohmann::json::exception without epoch,
  // train_loss, val_loss or best; the other fields keep their defaults when absent.
  static EpochResult FromJson(const nlohmann::json& j);
};

struct TrainResult {
  std::vector<EpochResult> epochs;  // this run's and, after --resume, the earlier ones
  int best_epoch = -1;
  double best_selection_loss = 0.0;  // what picks the best epoch: its validation loss, or its
                                     // training loss when there is no validation cache
  std::string model_path;
  // init_model only: the parameter tensors copied from it, and those that start fresh (a head the
  // init model does not have, where only pose_solver differs).
  int init_copied = 0, init_fresh = 0;
};

// Data-parallel hooks (train/distributed.h): this process's rank among world_size, and a sum
// over processes of the gradients and of a few scalars. world_size 1 needs none.
struct ParallelContext {
  int rank = 0;
  int world_size = 1;
  std::function<void(std::vector<torch::Tensor>&)> all_reduce_sum;
};

// progress(epoch, batch, batches, running loss) after each step.
using TrainProgress = std::function<void(int, int, int, double)>;

// nullopt with *error on unreadable caches, a checkpoint that does not match, or a write failure.
std::optional<TrainResult> Train(const TrainOptions& options, const TrainProgress& progress,
                                 std::string* error, const ParallelContext& parallel = {});

// The errors of one estimate on every pair of a cache, in degrees.
struct MethodErrors {
  std::vector<double> err_t;  // translation direction
  std::vector<double> err_R;  // rotation
};

// Errors of a model on every pair of a cache, in cache order.
struct CacheEvaluation {
  MethodErrors geometric;  // the geometric pose (180 where geometry failed)
  MethodErrors network;    // the network alone
  MethodErrors output;     // the model's output: fused, or the network's for a model without fusion
  std::vector<bool> geometry_ok;
  double loss = NAN;  // mean training loss of the output over the cache
};
std::optional<CacheEvaluation> EvaluateOnCache(PoseNet& net, const std::string& cache,
                                               int batch_size, std::string* error);

// The ablation "Median Uncertainty": log of the median lambda_g of the successful pairs.
std::optional<std::array<double, 5>> MedianLogLambda(const std::string& cache, int max_pairs,
                                                     std::string* error);

}  // namespace uafusion
