#include "uafusion/eval/pose_metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace uafusion {

PoseErrors ComputePoseErrors(const RelativePose& est, const RelativePose& gt) {
  PoseErrors e;
  e.rot_deg = RotationErrorDeg(est.R, gt.R);
  const double t = TranslationAngleErrorDeg(est.t, gt.t);
  e.trans_deg = std::isnan(t) ? t : std::min(t, 180.0 - t);
  return e;
}

std::vector<double> PoseAuc(std::vector<double> errors, const std::vector<double>& thresholds) {
  std::vector<double> out;
  if (errors.empty()) return std::vector<double>(thresholds.size(), 0.0);
  std::sort(errors.begin(), errors.end());
  const size_t n = errors.size();
  // Recall curve through (0, 0) and (e_k, (k + 1) / n), trapezoids up to t, flat from the last
  // error below t: exactly SuperGlue's pose_auc.
  for (double t : thresholds) {
    double area = 0.0, prev_e = 0.0, prev_r = 0.0;
    for (size_t k = 0; k < n; ++k) {
      const double e = errors[k], r = double(k + 1) / n;
      if (e >= t) break;
      area += 0.5 * (prev_r + r) * (e - prev_e);
      prev_e = e;
      prev_r = r;
    }
    area += prev_r * (t - prev_e);
    out.push_back(100.0 * area / t);
  }
  return out;
}

ErrorSummary SummarizeErrors(const std::vector<PoseErrors>& errors, int failures) {
  ErrorSummary s;
  s.pairs = static_cast<int>(errors.size());
  s.failures = failures;
  std::vector<double> r, t, m;
  for (const auto& e : errors) {
    r.push_back(e.rot_deg);
    if (!std::isnan(e.trans_deg)) t.push_back(e.trans_deg);
    m.push_back(std::isnan(e.trans_deg) ? e.rot_deg : std::max(e.rot_deg, e.trans_deg));
  }
  s.rot_err_mean = Mean(r);
  s.rot_err_median = Median(r);
  s.trans_err_mean = Mean(t);
  s.trans_err_median = Median(t);
  const auto auc = PoseAuc(m, {5.0, 10.0, 20.0});
  s.auc5 = auc[0];
  s.auc10 = auc[1];
  s.auc20 = auc[2];
  return s;
}

}  // namespace uafusion
