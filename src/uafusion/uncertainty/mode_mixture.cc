#include "uafusion/uncertainty/mode_mixture.h"

#include <Eigen/Cholesky>
#include <cmath>

namespace uafusion {

namespace {

// Below this total weight of the others the widening changes no digit a user reads.
constexpr double kNegligibleWeight = 1e-6;

}  // namespace

std::vector<double> MinimumWeights(double best_cost, const std::vector<PoseMinimum>& minima,
                                   double sigma2) {
  std::vector<double> w;
  w.reserve(minima.size());
  for (const PoseMinimum& m : minima)
    w.push_back(std::exp(-std::max(0.0, m.cost - best_cost) / sigma2));
  return w;
}

PoseUncertainty WidenByOtherMinima(const PoseUncertainty& best, const PoseVector& theta_best,
                                   double best_cost, const std::vector<PoseMinimum>& minima,
                                   double sigma2) {
  if (!best.valid || minima.empty() || !(sigma2 > 0.0)) return best;
  const std::vector<double> w = MinimumWeights(best_cost, minima, sigma2);
  double total = 1.0;
  for (double wj : w) total += wj;
  if (total - 1.0 < kNegligibleWeight) return best;
  PoseMatrix sigma = best.covariance / total;
  for (size_t j = 0; j < minima.size(); ++j) {
    const PoseVector d = ThetaDifference(theta_best, minima[j].theta);
    sigma += w[j] / total * (minima[j].covariance + d * d.transpose());
  }
  const Eigen::LDLT<PoseMatrix> ldlt(sigma);
  if (ldlt.info() != Eigen::Success || !sigma.allFinite()) return best;
  PoseUncertainty out = best;
  out.covariance = sigma;
  out.information = ldlt.solve(PoseMatrix::Identity());
  for (int k = 0; k < kNumPoseParams; ++k)
    out.inverse_variances[k] = best.inverse_variances[k] > 0.0 ? 1.0 / sigma(k, k) : 0.0;
  return out;
}

}  // namespace uafusion
