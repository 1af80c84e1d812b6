#include "uafusion/fusion/minimum_choice.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace uafusion {

namespace {

// log N(theta_d; theta_k, Sigma_k + Sigma_d) up to the constant all minima share; -inf where the
// sum is not positive definite.
double LogLikelihoodOfNetwork(const WeightedMinimum& m, const PoseVector& theta_d,
                              const PoseVector& lambda_d) {
  PoseMatrix s = m.covariance;
  s.diagonal() += lambda_d.cwiseInverse();
  const Eigen::LLT<PoseMatrix> llt(s);
  if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  const PoseVector d = ThetaDifference(m.theta, theta_d);
  const PoseMatrix L = llt.matrixL();
  return -0.5 * d.dot(llt.solve(d)) - L.diagonal().array().log().sum();
}

}  // namespace

MinimumChoice ChooseGeometricMinimum(const std::vector<WeightedMinimum>& minima,
                                     const PoseVector& theta_d, const PoseVector& lambda_d) {
  if (minima.empty()) throw std::invalid_argument("ChooseGeometricMinimum: no minimum");
  if (!(lambda_d.array() > 0.0).all() || !lambda_d.allFinite())
    throw std::invalid_argument("ChooseGeometricMinimum: lambda_d must be positive and finite");
  std::vector<double> log_p(minima.size());
  for (size_t k = 0; k < minima.size(); ++k)
    log_p[k] =
        std::log(minima[k].selection_weight) + LogLikelihoodOfNetwork(minima[k], theta_d, lambda_d);
  MinimumChoice c;
  for (size_t k = 1; k < minima.size(); ++k)
    if (log_p[k] > log_p[c.index]) c.index = k;
  double total = 0.0;
  c.posterior.resize(minima.size());
  for (size_t k = 0; k < minima.size(); ++k)
    total += c.posterior[k] = std::isfinite(log_p[k]) ? std::exp(log_p[k] - log_p[c.index]) : 0.0;
  for (size_t k = 0; k < minima.size(); ++k)  // no likelihood at all: geometry's weights
    c.posterior[k] = total > 0.0 ? c.posterior[k] / total : minima[k].selection_weight;
  return c;
}

PoseVector InverseVariancesAbout(const std::vector<WeightedMinimum>& minima, size_t k) {
  return MixtureCovarianceAbout(minima, k).diagonal().cwiseInverse();
}

PoseVector WidenFusedByMixture(const std::vector<WeightedMinimum>& minima, size_t k,
                               const PoseVector& theta_f, const PoseVector& lambda_f) {
  if (k >= minima.size()) throw std::invalid_argument("WidenFusedByMixture: no such minimum");
  PoseVector var = PoseVector::Zero();
  for (size_t j = 0; j < minima.size(); ++j) {
    const PoseVector d = ThetaDifference(theta_f, minima[j].theta);
    const PoseVector own =
        j == k ? PoseVector(lambda_f.cwiseInverse()) : PoseVector(minima[j].covariance.diagonal());
    var += minima[j].weight * (own + d.cwiseAbs2());
  }
  return var.cwiseInverse();
}

}  // namespace uafusion
