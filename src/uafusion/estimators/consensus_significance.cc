#include "uafusion/estimators/consensus_significance.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "uafusion/estimators/essential_ransac.h"

namespace uafusion {

namespace {

constexpr int kSampleSize = 5;           // the 5-point solver's sample
constexpr double kModelsPerSample = 10;  // its most real solutions
constexpr double kMinDistancePx = 0.1;   // keypoints are located no better: an exact fit (0 px)
                                         // is not infinitely unlikely by chance
constexpr double kInf = std::numeric_limits<double>::infinity();

// Distance of each x1 to the epipolar line F x0 in image 1, pixels (+inf where undefined).
std::vector<double> LineDistancesPx(const Correspondences& m, const Camera& c0, const Camera& c1,
                                    const RelativePose& pose) {
  const Eigen::Matrix3d F = FundamentalFromPose(c0, c1, pose);
  std::vector<double> d(m.size());
  for (size_t i = 0; i < m.size(); ++i) {
    const Eigen::Vector3d l = F * m.x0[i].homogeneous();
    const double norm = l.head<2>().norm();
    d[i] = norm > 0.0 ? std::abs(m.x1[i].homogeneous().dot(l)) / norm : kInf;
    if (!std::isfinite(d[i])) d[i] = kInf;  // NaN sorts nowhere: it counts as no fit
  }
  return d;
}

// log10 of 2 D / A over the bounding box of image 1's points: alpha(eps) = that * eps.
double Log10AlphaPerPixel(const Correspondences& m) {
  Eigen::Vector2d lo = m.x1[0], hi = m.x1[0];
  for (const auto& x : m.x1) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  const Eigen::Vector2d size = hi - lo;
  const double area = size.x() * size.y();
  if (!(area > 0.0) || !std::isfinite(area)) return kInf;
  return std::log10(2.0 * size.norm() / area);
}

}  // namespace

ConsensusSignificance EpipolarConsensusSignificance(const Correspondences& matches,
                                                    const Camera& camera0, const Camera& camera1,
                                                    const RelativePose& cam1_from_cam0) {
  ConsensusSignificance best;
  best.log10_nfa = kInf;
  const int n = static_cast<int>(matches.size());
  if (n <= kSampleSize) return best;
  const double log10_alpha_px = Log10AlphaPerPixel(matches);
  if (!std::isfinite(log10_alpha_px)) return best;
  std::vector<double> d = LineDistancesPx(matches, camera0, camera1, cam1_from_cam0);
  std::sort(d.begin(), d.end());
  // log10 C(n, k) and log10 C(k, 5) are carried from k - 1 to k (no lgamma: it writes a global).
  double log10_c_nk = 0.0;  // C(n, 0)
  for (int k = 1; k <= kSampleSize; ++k) log10_c_nk += std::log10((n - k + 1.0) / k);
  double log10_c_k5 = 0.0;  // C(5, 5)
  const double log10_trials = std::log10(kModelsPerSample * (n - kSampleSize));
  for (int k = kSampleSize + 1; k <= n; ++k) {
    log10_c_nk += std::log10((n - k + 1.0) / k);
    log10_c_k5 += std::log10(k / (k - kSampleSize + 0.0));
    const double eps = d[k - 1];
    if (!std::isfinite(eps)) break;
    const double log10_alpha =
        std::min(0.0, log10_alpha_px + std::log10(std::max(eps, kMinDistancePx)));
    const double nfa = log10_trials + log10_c_nk + log10_c_k5 + (k - kSampleSize) * log10_alpha;
    if (nfa < best.log10_nfa) best = {nfa, k, eps};
  }
  return best;
}

}  // namespace uafusion
