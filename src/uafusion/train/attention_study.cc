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

std::optional<std::vector<AttentionDistanceCurve>> StudyAttention(
    std::vector<PoseNet> nets, const std::string& cache, const AttentionStudyOptions& options,
    const std::function<void(int64_t, int64_t)>& progress, std::string* error) {
  options.Check();
  if (nets.empty()) throw std::invalid_argument("StudyAttention needs at least one model");
  const NetConfig& config = nets[0]->config();
  for (const PoseNet& net : nets) {
    if (!HasAttention(net->config()))
      throw std::invalid_argument("the model has no self-attention layer (point_encoder)");
    if (ToJson(net->config()) != ToJson(config))
      throw std::invalid_argument("StudyAttention's models must share one config");
  }
  std::optional<TrainingCacheReader> reader = TrainingCacheReader::Open(cache, error);
  if (!reader) return std::nullopt;
  const int64_t total =
      options.max_pairs > 0 ? std::min<int64_t>(options.max_pairs, reader->size()) : reader->size();
  torch::NoGradGuard no_grad;
  for (PoseNet& net : nets) net->eval();
  std::vector<AttentionDistanceAccumulator> acc(nets.size(),
                                                AttentionDistanceAccumulator(options.distance));
  using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  for (int64_t row = 0; row < total; ++row) {
    std::optional<CachedPair> pair = reader->Read(row, error);
    if (!pair) return std::nullopt;
    // The evaluation subset, the same as MakePoseBatch's without seeds: row k of the network's
    // input is correspondence chosen[k].
    const std::vector<int> chosen =
        SelectPoints(static_cast<int>(pair->px.size()), config.max_points, nullptr);
    // Fewer than 3: nothing to rank (and no attention at all when empty).
    if (chosen.size() >= 3) {
      const PoseBatch batch = MakePoseBatch({*pair}, config, nullptr);
      std::vector<Eigen::Vector4f> px;
      for (int k : chosen) px.push_back(pair->px[k]);
      const int64_t n = static_cast<int64_t>(chosen.size());
      for (size_t m = 0; m < nets.size(); ++m) {
        const torch::Tensor a = nets[m]->forward(batch.input, true).attention[0].contiguous();
        acc[m].Add(Eigen::Map<const RowMajor>(a.data_ptr<float>(), n, n), px);
      }
    }
    if (progress) progress(row + 1, total);
  }
  std::vector<AttentionDistanceCurve> curves;
  for (const AttentionDistanceAccumulator& a : acc) curves.push_back(a.Result());
  return curves;
}

}  // namespace uafusion
