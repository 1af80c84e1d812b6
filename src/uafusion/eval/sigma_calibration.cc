#include "uafusion/eval/sigma_calibration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "uafusion/util/json_number.h"
#include "uafusion/util/statistics.h"

namespace uafusion {

double NormalCoverage(double k) { return std::erf(k / std::sqrt(2.0)); }

double NormalQuantileForCoverage(double p) {
  if (!(p > 0.0 && p < 1.0))
    throw std::invalid_argument("NormalQuantileForCoverage: p must be in (0, 1)");
  // Bisection on erf, which is monotone: 200 halvings of [0, 40] reach double precision.
  double lo = 0.0, hi = 40.0;
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    (NormalCoverage(mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::vector<double> ReliabilityLevels() {
  return {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95};
}

double ShareWithin(const std::vector<double>& z, double k) {
  if (z.empty()) return std::nan("");
  const auto n = std::count_if(z.begin(), z.end(), [k](double v) { return std::abs(v) <= k; });
  return static_cast<double>(n) / z.size();
}

std::vector<double> ObservedCoverage(const std::vector<double>& z,
                                     const std::vector<double>& levels) {
  std::vector<double> out;
  for (double p : levels) out.push_back(ShareWithin(z, NormalQuantileForCoverage(p)));
  return out;
}

double FitSigmaScale(const std::vector<double>& z) {
  std::vector<double> z2;
  for (double v : z) z2.push_back(v * v);
  const double m = Median(z2);
  if (std::isnan(m)) return m;
  return std::sqrt(std::max(m, std::numeric_limits<double>::min()) / kMedianChiSquare1);
}

void SigmaCalibration::Check() const {
  for (const PoseVector* v :
       {&geometric_scale, &network_scale, &fused_scale,
        network_scale_without_geometry ? &*network_scale_without_geometry : &network_scale})
    if (!(v->array() > 0.0).all() || !v->allFinite())
      throw std::invalid_argument("SigmaCalibration: every scale must be finite and positive");
  if (fit_pairs < 0) throw std::invalid_argument("SigmaCalibration: fit_pairs < 0");
}

PoseVector ScaleInverseVariances(const PoseVector& lambda, const PoseVector& sigma_scale) {
  return (lambda.array() / sigma_scale.array().square()).matrix();
}

namespace {

nlohmann::json Five(const PoseVector& v) { return {v[0], v[1], v[2], v[3], v[4]}; }

PoseVector FiveFrom(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != 5)
    throw std::invalid_argument(std::string("calibration field '") + key + "' must be 5 numbers");
  PoseVector v;
  for (int i = 0; i < 5; ++i) v[i] = j[key][i].get<double>();
  return v;
}

}  // namespace

nlohmann::json ToJson(const SigmaCalibration& c) {
  nlohmann::json j = {{"geometric_scale", Five(c.geometric_scale)},
                      {"network_scale", Five(c.network_scale)},
                      {"fused_scale", Five(c.fused_scale)},
                      {"reweight", c.reweight},
                      {"source", c.source},
                      {"fit_pairs", c.fit_pairs},
                      {"report", c.report}};
  // Only where fitted, so that a model file written before it loads and saves again unchanged.
  // A binary older than the key ignores it (and uses network_scale everywhere).
  if (c.network_scale_without_geometry)
    j["network_scale_without_geometry"] = Five(*c.network_scale_without_geometry);
  if (!c.geometric_ransac.empty()) j["geometric_ransac"] = c.geometric_ransac;
  if (!c.geometric_sigma_correction.empty())
    j["geometric_sigma_correction"] = c.geometric_sigma_correction;
  return j;
}

SigmaCalibration SigmaCalibrationFromJson(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("calibration must be a JSON object");
  SigmaCalibration c;
  try {
    c.geometric_scale = FiveFrom(j, "geometric_scale");
    c.network_scale = FiveFrom(j, "network_scale");
    c.fused_scale = FiveFrom(j, "fused_scale");
    if (j.contains("network_scale_without_geometry"))
      c.network_scale_without_geometry = FiveFrom(j, "network_scale_without_geometry");
    c.reweight = j.value("reweight", false);
    c.source = j.value("source", "");
    c.fit_pairs = JsonInteger<int>(j, "fit_pairs", 0);
    c.geometric_ransac = j.value("geometric_ransac", "");
    c.geometric_sigma_correction = j.value("geometric_sigma_correction", "");
    c.report = j.value("report", nlohmann::json::object());
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("calibration: ") + e.what());
  }
  c.Check();
  return c;
}

}  // namespace uafusion
