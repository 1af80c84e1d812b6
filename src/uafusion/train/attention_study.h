// The network side of the paper's Fig. 8: runs a model over a training cache and feeds its last
// attention layer, with the pixel positions of the same correspondences, to
// eval/attention_distance.h.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "uafusion/eval/attention_distance.h"
#include "uafusion/net/pose_net.h"

namespace uafusion {

struct AttentionStudyOptions {
  int max_pairs = 0;                  // 0: every pair of the cache
  AttentionDistanceOptions distance;  // percentiles of the curve
  void Check() const;                 // throws std::invalid_argument
};

// True when the model has a self-attention layer to study (the attention GNN, attention on).
bool HasAttention(const NetConfig& config);

// One curve per model (held by reference, as torch modules are), in order, from one pass over the
// cache: the models (a trained one and its untrained control, say) must share one config, and see
// the same pairs and correspondences. progress(done, total) after each pair. nullopt with *error on
// an unreadable cache. Throws std::invalid_argument when a model has no attention (HasAttention) or
// the configs differ.
std::optional<std::vector<AttentionDistanceCurve>> StudyAttention(
    std::vector<PoseNet> nets, const std::string& cache, const AttentionStudyOptions& options,
    const std::function<void(int64_t, int64_t)>& progress, std::string* error);

}  // namespace uafusion
