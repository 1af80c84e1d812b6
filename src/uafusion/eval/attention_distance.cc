#include "uafusion/eval/attention_distance.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace uafusion {

void AttentionDistanceOptions::Check() const {
  if (num_percentiles < 2) throw std::invalid_argument("num_percentiles must be at least 2");
}

namespace {

// Ranks 0..n-1 with ties given their mean rank, as Spearman's coefficient needs.
std::vector<double> Ranks(const std::vector<double>& v) {
  std::vector<int> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return v[a] < v[b]; });
  std::vector<double> rank(v.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    for (size_t k = i; k <= j; ++k) rank[order[k]] = 0.5 * double(i + j);
    i = j + 1;
  }
  return rank;
}

// Pearson correlation of the ranks; 0 when either side is constant (no order to agree with).
double Spearman(const std::vector<double>& x, const std::vector<double>& y) {
  const std::vector<double> rx = Ranks(x), ry = Ranks(y);
  const double n = double(x.size()), mean = (n - 1) / 2;
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sxy += (rx[i] - mean) * (ry[i] - mean);
    sxx += (rx[i] - mean) * (rx[i] - mean);
    syy += (ry[i] - mean) * (ry[i] - mean);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

}  // namespace

AttentionDistanceAccumulator::AttentionDistanceAccumulator(const AttentionDistanceOptions& o)
    : options_(o), sum_distance_(o.num_percentiles, 0.0) {
  options_.Check();
}

void AttentionDistanceAccumulator::Add(const Eigen::MatrixXf& attention,
                                       const std::vector<Eigen::Vector4f>& px) {
  const int n = static_cast<int>(px.size());
  if (attention.rows() != n || attention.cols() != n)
    throw std::invalid_argument("attention must be N x N for N correspondences");
  if (n < 3) return;
  const int m = n - 1, np = options_.num_percentiles;
  std::vector<double> a(m), d(m);
  std::vector<int> order(m);
  for (int i = 0; i < n; ++i) {
    for (int j = 0, k = 0; j < n; ++j) {
      if (j == i) continue;
      a[k] = attention(i, j);
      d[k++] = 0.5 * ((px[i].head<2>() - px[j].head<2>()).norm() +
                      (px[i].tail<2>() - px[j].tail<2>()).norm());
    }
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return a[x] < a[y]; });
    for (int p = 0; p < np; ++p) {
      // Linear interpolation between the two ranks around the percentile.
      const double pos = double(p) / (np - 1) * (m - 1);
      const int lo = static_cast<int>(std::floor(pos)), hi = std::min(lo + 1, m - 1);
      const double w = pos - lo;
      sum_distance_[p] += (1 - w) * d[order[lo]] + w * d[order[hi]];
    }
    sum_all_ += std::accumulate(d.begin(), d.end(), 0.0) / m;
    sum_spearman_ += Spearman(a, d);
    ++points_;
  }
  ++pairs_;
}

AttentionDistanceCurve AttentionDistanceAccumulator::Result() const {
  AttentionDistanceCurve c;
  const int np = options_.num_percentiles;
  const double k = points_ > 0 ? 1.0 / double(points_) : 0.0;
  for (int p = 0; p < np; ++p) {
    c.percentile.push_back(100.0 * p / (np - 1));
    c.mean_distance_px.push_back(sum_distance_[p] * k);
  }
  c.mean_all_px = sum_all_ * k;
  c.mean_spearman = sum_spearman_ * k;
  c.points = points_;
  c.pairs = pairs_;
  return c;
}

}  // namespace uafusion
