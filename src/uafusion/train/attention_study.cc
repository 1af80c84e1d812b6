#include "uafusion/train/attention_study.h"

#include <stdexcept>

#include "uafusion/data/training_cache.h"
#include "uafusion/train/cache_batch.h"

namespace uafusion {

void AttentionStudyOptions::Check() const {
  if (max_pairs < 0) throw std::invalid_argument("max_pairs must be >= 0");
  distance.Check();
}

bool HasAttention(const NetConfig& config) {
  return config.point_encoder == PointEncoder::kAttentionGnn;
}

std::optional<AttentionDistanceCurve> StudyAttention(
    PoseNet& net, const std::string& cache, const AttentionStudyOptions& options,
    const std::function<void(int64_t, int64_t)>& progress, std::string* error) {
  options.Check();
  if (!HasAttention(net->config()))
    throw std::invalid_argument("the model has no self-attention layer (point_encoder)");
  std::optional<TrainingCacheReader> reader = TrainingCacheReader::Open(cache, error);
  if (!reader) return std::nullopt;
  const int64_t total =
      options.max_pairs > 0 ? std::min<int64_t>(options.max_pairs, reader->size()) : reader->size();
  torch::NoGradGuard no_grad;
  net->eval();
  AttentionDistanceAccumulator acc(options.distance);
  for (int64_t row = 0; row < total; ++row) {
    std::optional<CachedPair> pair = reader->Read(row, error);
    if (!pair) return std::nullopt;
    // The evaluation subset, the same as MakePoseBatch's without seeds: row k of the network's
    // input is correspondence chosen[k].
    const std::vector<int> chosen =
        SelectPoints(static_cast<int>(pair->px.size()), net->config().max_points, nullptr);
    if (chosen.size() < 3) {  // nothing to rank (and no attention at all when empty)
      if (progress) progress(row + 1, total);
      continue;
    }
    const PoseBatch batch = MakePoseBatch({*pair}, net->config(), nullptr);
    const torch::Tensor a = net->forward(batch.input, true).attention[0].contiguous();
    const int64_t n = static_cast<int64_t>(chosen.size());
    Eigen::MatrixXf attention(n, n);
    auto acc_a = a.accessor<float, 2>();
    for (int64_t i = 0; i < n; ++i)
      for (int64_t j = 0; j < n; ++j) attention(i, j) = acc_a[i][j];
    std::vector<Eigen::Vector4f> px;
    for (int k : chosen) px.push_back(pair->px[k]);
    acc.Add(attention, px);
    if (progress) progress(row + 1, total);
  }
  return acc.Result();
}

}  // namespace uafusion
