#include "uafusion/uncertainty/mode_mixture.h"

#include <Eigen/Cholesky>
#include <cmath>

namespace uafusion {

namespace {

// Below this total weight of the others the widening changes no digit a user reads.
constexpr double kNegligibleWeight = 1e-6;

}  // namespace

std::vector<double> MinimumWeights(double best_cost, const std::vector<PoseMinimum>& minima,
                                   double sigma2, double PoseMinimum::*cost) {
  std::vector<double> w;
  w.reserve(minima.size());
  for (const PoseMinimum& m : minima)
    w.push_back(std::exp(-std::max(0.0, m.*cost - best_cost) / sigma2));
  return w;
}

std::vector<WeightedMinimum> MixtureOfMinima(const PoseVector& theta_best,
                                             const PoseMatrix& covariance_best, double best_cost,
                                             double best_selection_cost,
                                             const std::vector<PoseMinimum>& minima,
                                             double sigma2) {
  std::vector<WeightedMinimum> mixture = {{theta_best, covariance_best, 1.0, 1.0}};
  if (minima.empty() || !(sigma2 > 0.0)) return mixture;
  const std::vector<double> w = MinimumWeights(best_cost, minima, sigma2);
  const std::vector<double> ws =
      MinimumWeights(best_selection_cost, minima, sigma2, &PoseMinimum::selection_cost);
  double total = 1.0, selection_total = 1.0;
  for (size_t j = 0; j < minima.size(); ++j) {
    total += w[j];
    selection_total += ws[j];
  }
  if (total - 1.0 < kNegligibleWeight) return mixture;
  mixture.front() = {theta_best, covariance_best, 1.0 / total, 1.0 / selection_total};
  for (size_t j = 0; j < minima.size(); ++j)
    mixture.push_back(
        {minima[j].theta, minima[j].covariance, w[j] / total, ws[j] / selection_total});
  return mixture;
}

PoseMatrix MixtureCovarianceAbout(const std::vector<WeightedMinimum>& mixture, size_t k) {
  PoseMatrix sigma = PoseMatrix::Zero();
  for (const WeightedMinimum& m : mixture) {
    const PoseVector d = ThetaDifference(mixture.at(k).theta, m.theta);
    sigma += m.weight * (m.covariance + d * d.transpose());
  }
  return sigma;
}

PoseUncertainty WidenByOtherMinima(const PoseUncertainty& best, const PoseVector& theta_best,
                                   double best_cost, const std::vector<PoseMinimum>& minima,
                                   double sigma2) {
  if (!best.valid) return best;
  return WidenByMixture(
      best, MixtureOfMinima(theta_best, best.covariance, best_cost, best_cost, minima, sigma2));
}

PoseUncertainty WidenByMixture(const PoseUncertainty& best,
                               const std::vector<WeightedMinimum>& mixture) {
  if (!best.valid || mixture.size() < 2) return best;
  const PoseMatrix sigma = MixtureCovarianceAbout(mixture, 0);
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
