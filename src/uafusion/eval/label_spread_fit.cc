#include "uafusion/eval/label_spread_fit.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "uafusion/eval/sigma_calibration.h"
#include "uafusion/util/statistics.h"

namespace uafusion {

namespace {

constexpr double kMinScale = 1e-6, kMaxScale = 1e6;  // the scales searched

// The samples at the given indices.
void Take(const std::vector<double>& e, const std::vector<double>& s,
          const std::vector<size_t>& idx, std::vector<double>* e_out, std::vector<double>* s_out) {
  for (size_t i : idx) e_out->push_back(e[i]), s_out->push_back(s[i]);
}

// log(scale of the smaller-sigma half) - log(scale of the larger-sigma half) at a label spread:
// positive while the small sigmas are the more over-confident ones.
struct HalvesGap {
  std::vector<double> e_low, s_low, e_high, s_high;
  double operator()(double label_sigma) const {
    return std::log(FitSigmaScaleBesideLabelSpread(e_low, s_low, label_sigma)) -
           std::log(FitSigmaScaleBesideLabelSpread(e_high, s_high, label_sigma));
  }
};

}  // namespace

double MedianZSquared(const std::vector<double>& errors, const std::vector<double>& sigmas,
                      double scale, double label_sigma) {
  std::vector<double> z2(errors.size());
  for (size_t i = 0; i < errors.size(); ++i)
    z2[i] =
        errors[i] * errors[i] / (scale * scale * sigmas[i] * sigmas[i] + label_sigma * label_sigma);
  return Median(z2);
}

double FitSigmaScaleBesideLabelSpread(const std::vector<double>& errors,
                                      const std::vector<double>& sigmas, double label_sigma) {
  if (errors.size() != sigmas.size())
    throw std::invalid_argument("FitSigmaScaleBesideLabelSpread: lengths differ");
  if (errors.empty()) return std::nan("");
  if (label_sigma == 0.0) {
    std::vector<double> z(errors.size());
    for (size_t i = 0; i < z.size(); ++i) z[i] = errors[i] / sigmas[i];
    return std::clamp(FitSigmaScale(z), kMinScale, kMaxScale);
  }
  // The median z^2 falls as the scale grows: bisection on log(scale).
  double lo = kMinScale, hi = kMaxScale;
  if (MedianZSquared(errors, sigmas, lo, label_sigma) <= kMedianChiSquare1) return lo;
  if (MedianZSquared(errors, sigmas, hi, label_sigma) >= kMedianChiSquare1) return hi;
  for (int i = 0; i < 100; ++i) {
    const double mid = std::sqrt(lo * hi);
    const bool stalled = mid == lo || mid == hi;  // at double precision: the last step that moves
    (MedianZSquared(errors, sigmas, mid, label_sigma) > kMedianChiSquare1 ? lo : hi) = mid;
    if (stalled) break;
  }
  return std::sqrt(lo * hi);
}

SigmaScaleAndLabelSpread FitSigmaScaleAndLabelSpread(const std::vector<double>& errors,
                                                     const std::vector<double>& sigmas) {
  if (errors.size() != sigmas.size())
    throw std::invalid_argument("FitSigmaScaleAndLabelSpread: lengths differ");
  SigmaScaleAndLabelSpread out;
  out.scale = FitSigmaScaleBesideLabelSpread(errors, sigmas, 0.0);
  if (errors.size() < 4) return out;
  std::vector<size_t> order(errors.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return sigmas[a] < sigmas[b]; });
  const size_t half = order.size() / 2;
  HalvesGap gap;
  Take(errors, sigmas, {order.begin(), order.begin() + half}, &gap.e_low, &gap.s_low);
  Take(errors, sigmas, {order.begin() + half, order.end()}, &gap.e_high, &gap.s_high);
  if (!(gap(0.0) > 0.0)) return out;
  // The first spread on a log grid from 1e-4 to 10 median |e| that closes the gap, then bisection
  // between it and the grid point before.
  std::vector<double> abs_e(errors.size());
  for (size_t i = 0; i < errors.size(); ++i) abs_e[i] = std::abs(errors[i]);
  const double m = Median(abs_e);
  if (!(m > 0.0)) return out;
  double lo = 0.0, hi = 0.0;
  for (int k = 0; k <= 100 && hi == 0.0; ++k) {
    const double label = m * 1e-4 * std::pow(1e5, k / 100.0);
    (gap(label) > 0.0 ? lo : hi) = label;
  }
  if (hi == 0.0) hi = lo;  // never closed: the largest spread searched
  for (int i = 0; i < 60 && hi > lo; ++i) {
    const double mid = 0.5 * (lo + hi);
    const bool stalled = mid == lo || mid == hi;  // as above
    (gap(mid) > 0.0 ? lo : hi) = mid;
    if (stalled) break;
  }
  out.label_sigma = hi;
  out.scale = FitSigmaScaleBesideLabelSpread(errors, sigmas, out.label_sigma);
  return out;
}

}  // namespace uafusion
