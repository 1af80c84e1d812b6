// The paper's Fig. 8 (Sec. 4.4): how far apart, in pixels, are the correspondences that attend to
// each other? For each correspondence i, its attentions a_ij to every other j in the last
// attention layer are sorted; the distance d_ij = (|x0_i - x0_j| + |x1_i - x1_j|) / 2 is read at
// each attention percentile and averaged over every i of every pair. Two summaries go with the
// curve: the mean distance to all the others (what attention blind to position would give) and
// the mean over i of the Spearman rank correlation between a_ij and d_ij (negative: closer points
// get more attention).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace uafusion {

struct AttentionDistanceOptions {
  int num_percentiles = 21;  // evenly spaced from 0 (least attended) to 100 (most attended)
  void Check() const;        // throws std::invalid_argument
};

struct AttentionDistanceCurve {
  std::vector<double> percentile;        // 0..100
  std::vector<double> mean_distance_px;  // at each percentile, averaged over correspondences
  double mean_all_px = 0.0;              // mean distance to all the others
  double mean_spearman = 0.0;            // mean over correspondences of rank corr(a_ij, d_ij)
  int64_t points = 0;                    // correspondences averaged over
  int pairs = 0;                         // pairs that contributed
};

class AttentionDistanceAccumulator {
 public:
  explicit AttentionDistanceAccumulator(const AttentionDistanceOptions& options = {});
  // attention: N x N, row i is i's attention to each j (a softmax over j). px: N rows x0 y0 x1 y1
  // in pixels, in the same order. Pairs with fewer than 3 correspondences add nothing. Throws
  // std::invalid_argument when the sizes disagree.
  void Add(const Eigen::MatrixXf& attention, const std::vector<Eigen::Vector4f>& px);
  AttentionDistanceCurve Result() const;

 private:
  AttentionDistanceOptions options_;
  std::vector<double> sum_distance_;
  double sum_all_ = 0.0, sum_spearman_ = 0.0;
  int64_t points_ = 0;
  int pairs_ = 0;
};

}  // namespace uafusion
