#include "uafusion/estimators/consensus_significance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace uafusion {

namespace {

constexpr int kSampleSize = 5;           // the 5-point solver's sample
constexpr double kModelsPerSample = 10;  // its most real solutions

double Log10Choose(int n, int k) {
  return (std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0)) / std::log(10.0);
}

// log10 of 2 sqrt(2) D / A over the bounding box of image 1's points: alpha(eps) = that * eps.
double Log10AlphaPerPixel(const Correspondences& m) {
  Eigen::Vector2d lo = m.x1[0], hi = m.x1[0];
  for (const auto& x : m.x1) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  const Eigen::Vector2d size = hi - lo;
  const double area = size.x() * size.y();
  if (!(area > 0.0)) return std::numeric_limits<double>::infinity();
  return std::log10(2.0 * std::sqrt(2.0) * size.norm() / area);
}

}  // namespace

ConsensusSignificance EpipolarConsensusSignificance(const Correspondences& matches,
                                                    const std::vector<double>& sampson_px) {
  if (sampson_px.size() != matches.size())
    throw std::invalid_argument("EpipolarConsensusSignificance: one distance per match");
  ConsensusSignificance best;
  best.log10_nfa = std::numeric_limits<double>::infinity();
  const int n = static_cast<int>(matches.size());
  if (n <= kSampleSize) return best;
  const double log10_alpha_px = Log10AlphaPerPixel(matches);
  if (!std::isfinite(log10_alpha_px)) return best;
  std::vector<double> d = sampson_px;
  std::sort(d.begin(), d.end());
  const double log10_trials = std::log10(kModelsPerSample * (n - kSampleSize));
  for (int k = kSampleSize + 1; k <= n; ++k) {
    const double eps = d[k - 1];
    if (!std::isfinite(eps)) break;
    // alpha is a probability: at most 1, and an exact fit (eps 0) is bounded by a tenth of a pixel
    const double log10_alpha = std::min(0.0, log10_alpha_px + std::log10(std::max(eps, 0.1)));
    const double nfa = log10_trials + Log10Choose(n, k) + Log10Choose(k, kSampleSize) +
                       (k - kSampleSize) * log10_alpha;
    if (nfa < best.log10_nfa) best = {nfa, k, eps};
  }
  return best;
}

}  // namespace uafusion
