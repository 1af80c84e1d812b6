#include "uafusion/util/statistics.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace uafusion {

double Mean(const std::vector<double>& v) {
  return v.empty() ? std::nan("") : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  // Selection, not a sort: the same two order statistics in linear time.
  const size_t n = v.size(), k = n / 2;
  std::nth_element(v.begin(), v.begin() + k, v.end());
  if (n % 2) return v[k];
  return 0.5 * (*std::max_element(v.begin(), v.begin() + k) + v[k]);
}

double MedianHigh(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  const size_t k = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

namespace {
void CheckDof(int dof) {
  if (dof < 1 || dof > 64) throw std::invalid_argument("chi-square: dof must be in [1, 64]");
}
}  // namespace

double ChiSquareCdf(double x, int dof) {
  CheckDof(dof);
  if (!(x >= 0.0)) throw std::invalid_argument("ChiSquareCdf: x must be >= 0");
  if (dof % 2 == 0) {
    // 1 - e^{-x/2} sum_{j < dof/2} (x/2)^j / j!
    double term = 1.0, sum = 1.0;
    for (int j = 1; j < dof / 2; ++j) sum += term *= 0.5 * x / j;
    return 1.0 - std::exp(-0.5 * x) * sum;
  }
  // erf(sqrt(x/2)) - sqrt(2x/pi) e^{-x/2} sum_{j < (dof-1)/2} x^j / (1 3 5 ... (2j+1))
  double term = 1.0, sum = dof > 1 ? 1.0 : 0.0;
  for (int j = 1; j < (dof - 1) / 2; ++j) sum += term *= x / (2 * j + 1);
  return std::erf(std::sqrt(0.5 * x)) - std::sqrt(2.0 * x / M_PI) * std::exp(-0.5 * x) * sum;
}

double ChiSquareQuantile(double p, int dof) {
  CheckDof(dof);
  if (!(p > 0.0 && p < 1.0)) throw std::invalid_argument("ChiSquareQuantile: p must be in (0, 1)");
  // The CDF is monotone; [0, 2000] holds every quantile below 1 - 1e-16 for dof <= 64.
  double lo = 0.0, hi = 2000.0;
  for (int i = 0; i < 200 && hi - lo > 1e-13 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (ChiSquareCdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace uafusion
