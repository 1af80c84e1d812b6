#include "uafusion/pipeline/sigma_correction.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "uafusion/pipeline/geometric_pose.h"

namespace uafusion {

const std::vector<std::string>& SigmaFeatureNames() {
  static const std::vector<std::string> names = {
      "bias",          "planar",        "low_parallax",       "h_ratio",      "log_parallax",
      "log_inliers",   "inlier_share",  "log_residual_sigma", "log10_cond_4", "planar_alternate",
      "log_ransac_dR", "log_ransac_dt", "ransac_share",       "log_sigma"};
  return names;
}

namespace {

double SafeLog(double x, double floor) { return std::log(std::max(x, floor)); }

// Where RANSAC's pose and the final one disagree, the cost has more than one valley.
double TranslationChangeDeg(const GeometricPoseResult& r) {
  const double d = TranslationAngleErrorDeg(r.pose.t, r.ransac_pose.t);
  return std::isfinite(d) ? d : 0.0;
}

}  // namespace

SigmaFeatures GeometricSigmaFeatures(const GeometricPoseResult& r, int k) {
  const double inv_var = r.uncertainty.inverse_variances[k];
  const double sigma = inv_var > 0.0 ? 1.0 / std::sqrt(inv_var) : M_PI;
  SigmaFeatures f;
  f << 1.0, r.configuration == TwoViewConfiguration::kPlanar ? 1.0 : 0.0,
      r.configuration == TwoViewConfiguration::kLowParallax ? 1.0 : 0.0, r.h_ratio,
      SafeLog(r.median_parallax_deg, 1e-3), SafeLog(r.num_inliers, 1.0),
      r.num_matches > 0 ? double(r.num_inliers) / r.num_matches : 0.0,
      SafeLog(r.inlier_sigma_px, 1e-3),
      std::log10(std::max(r.uncertainty.condition_number, 1.0)) / 4.0,
      r.planar_alternative_taken ? 1.0 : 0.0,
      std::log1p(RotationErrorDeg(r.pose.R, r.ransac_pose.R)), std::log1p(TranslationChangeDeg(r)),
      r.num_inliers > 0 ? double(r.num_ransac_inliers) / r.num_inliers : 0.0, SafeLog(sigma, 1e-12);
  return f;
}

double ParallaxSnr(double median_parallax_deg, double inlier_sigma_px, double focal_px) {
  const double noise_angle = inlier_sigma_px / focal_px;
  if (!(noise_angle > 0.0)) return std::numeric_limits<double>::infinity();
  return median_parallax_deg * M_PI / 180.0 / noise_angle;
}

void SigmaCorrection::Check() const {
  if (!weights.allFinite()) throw std::invalid_argument("SigmaCorrection: non-finite weight");
  if (!(translation_floor >= 0.0 && std::isfinite(translation_floor)))
    throw std::invalid_argument("SigmaCorrection: translation_floor must be finite and >= 0");
  if (!(max_translation_floor > 0.0 && std::isfinite(max_translation_floor)))
    throw std::invalid_argument("SigmaCorrection: max_translation_floor must be finite and > 0");
  if (!(max_log_scale > 0.0 && std::isfinite(max_log_scale)))
    throw std::invalid_argument("SigmaCorrection: max_log_scale must be finite and > 0");
}

double SigmaCorrection::TranslationFloor(double rho) const {
  if (translation_floor == 0.0 || !(rho < std::numeric_limits<double>::infinity())) return 0.0;
  return std::min(max_translation_floor, translation_floor / std::max(rho * rho, 1e-12));
}

PoseVector SigmaCorrection::SigmaScale(const std::array<SigmaFeatures, kNumPoseParams>& features,
                                       double parallax_snr) const {
  PoseVector s = PoseVector::Ones();
  if (empty()) return s;
  for (int k = 0; k < kNumPoseParams; ++k) {
    const double log_s2 = weights.row(k).dot(features[k]);
    s[k] = std::exp(0.5 * std::clamp(log_s2, -max_log_scale, max_log_scale));
  }
  // The floor in quadrature, as a factor on the first-order sigma (the feature's own log sigma).
  const double floor = TranslationFloor(parallax_snr);
  for (const int k : {kAlpha, kBeta}) {
    const double ratio = floor / std::exp(features[k][kSigmaFeatures - 1]);
    s[k] = std::sqrt(s[k] * s[k] + ratio * ratio);
  }
  return s;
}

PoseVector SigmaCorrection::SigmaScale(const GeometricPoseResult& r) const {
  // The plane model's sigma (with its twin) is honest on its own (point-noise benchmark: NEES
  // mean 7.5 on planar scenes); a Student-t scale fitted over both modes' errors shrinks the
  // sigma of the twin that was not picked.
  if (r.planar_model_taken) return PoseVector::Ones();
  std::array<SigmaFeatures, kNumPoseParams> features;
  for (int k = 0; k < kNumPoseParams; ++k) features[k] = GeometricSigmaFeatures(r, k);
  return SigmaScale(features, r.parallax_snr);
}

std::string SigmaCorrectionRansacMismatch(const SigmaCorrection& c, RansacMethod method) {
  const std::string ransac = ToString(method);
  if (c.empty() || c.ransac.empty() || c.ransac == ransac) return "";
  return c.Name() + " was fitted on " + c.ransac + "'s poses and this run uses " + ransac +
         ", so its sigma may be off (fit one with uafusion fit-sigma --ransac " + ransac +
         ", or run " + c.ransac + ")";
}

std::string SigmaCorrectionSigmaMismatch(const SigmaCorrection& c, bool unscaled) {
  if (c.scale_by_residual_variance != unscaled) return "";
  return unscaled ? "fitted on the scaled sigma; drop --unscaled"
                  : "fitted on the unscaled sigma; add --unscaled";
}

void ApplySigmaCorrection(const SigmaCorrection& c, GeometricPoseResult* r) {
  r->sigma_scale = PoseVector::Ones();
  r->sigma_correction = c.Name();
  if (c.empty() || !r->uncertainty.valid) return;
  const PoseVector s = c.SigmaScale(*r);
  if (!s.allFinite()) return;  // a non-finite feature: the result fails on its own later
  PoseUncertainty& u = r->uncertainty;
  const PoseVector inv_s = s.cwiseInverse();
  u.information = inv_s.asDiagonal() * u.information * inv_s.asDiagonal();
  u.covariance = s.asDiagonal() * u.covariance * s.asDiagonal();
  u.inverse_variances = u.inverse_variances.cwiseProduct(inv_s.cwiseAbs2());
  r->sigma_scale = s;
}

void SigmaFitOptions::Check() const {
  if (!(student_nu >= 0.0 && std::isfinite(student_nu)))
    throw std::invalid_argument("SigmaFitOptions: student_nu must be >= 0 (0: Gaussian)");
  if (max_em_iterations < 1) throw std::invalid_argument("SigmaFitOptions: max_em_iterations < 1");
  if (!(ridge >= 0.0)) throw std::invalid_argument("SigmaFitOptions: ridge < 0");
  if (max_iterations < 1) throw std::invalid_argument("SigmaFitOptions: max_iterations < 1");
  if (!(tolerance > 0.0)) throw std::invalid_argument("SigmaFitOptions: tolerance <= 0");
  if (!(min_z2 > 0.0)) throw std::invalid_argument("SigmaFitOptions: min_z2 <= 0");
}

namespace {

using Weights = Eigen::Matrix<double, kSigmaFeatures, 1>;
using Hessian = Eigen::Matrix<double, kSigmaFeatures, kSigmaFeatures>;

// Mean 0.5 (w.f + z^2 exp(-w.f)) + ridge / 2 |w_1..|^2, and its gradient and Hessian.
double Objective(const std::vector<SigmaSample>& samples, const Weights& w,
                 const SigmaFitOptions& o, Weights* grad, Hessian* hess) {
  double sum = 0.0;
  if (grad) grad->setZero();
  if (hess) hess->setZero();
  for (const SigmaSample& s : samples) {
    const double a = w.dot(s.features);
    const double r = std::max(s.z2, o.min_z2) * std::exp(-a);
    sum += 0.5 * (a + r);
    if (grad) *grad += 0.5 * (1.0 - r) * s.features;
    if (hess) *hess += 0.5 * r * s.features * s.features.transpose();
  }
  const double n = static_cast<double>(samples.size());
  Weights penalized = w;
  penalized[0] = 0.0;  // the bias is free
  if (grad) *grad = *grad / n + o.ridge * penalized;
  if (hess) {
    *hess /= n;
    hess->diagonal().tail(kSigmaFeatures - 1).array() += o.ridge;
  }
  return sum / n + 0.5 * o.ridge * penalized.squaredNorm();
}

// One sample's negative log-likelihood (up to a constant) with log variance a in units of its
// first-order sigma^2: Student-t with options.student_nu, or Gaussian when that is 0.
double SampleNll(double a, double z2, const SigmaFitOptions& o) {
  const double r = std::max(z2, o.min_z2) * std::exp(-a);
  return o.student_nu == 0.0 ? 0.5 * (a + r)
                             : 0.5 * a + 0.5 * (o.student_nu + 1.0) * std::log1p(r / o.student_nu);
}

// Mean Student-t negative log-likelihood, up to a constant: 0.5 a + (nu + 1) / 2 log(1 + z^2 e^-a
// / nu), with a = w . f.
double StudentNll(const std::vector<SigmaSample>& samples, const Weights& w,
                  const SigmaFitOptions& o) {
  double sum = 0.0;
  for (const SigmaSample& s : samples) sum += SampleNll(w.dot(s.features), s.z2, o);
  return sum / static_cast<double>(samples.size());
}

Weights FitGaussian(const std::vector<SigmaSample>& samples, const SigmaFitOptions& o,
                    SigmaFitReport* report) {
  Weights w = Weights::Zero();
  SigmaFitReport rep;
  rep.samples = static_cast<int>(samples.size());
  if (samples.empty()) {
    if (report) *report = rep;
    return w;
  }
  Weights grad;
  Hessian hess;
  double f = Objective(samples, w, o, &grad, &hess);
  rep.nll_before = f;
  for (rep.iterations = 0; rep.iterations < o.max_iterations; ++rep.iterations) {
    // Levenberg-damped Newton: the Hessian is positive semi-definite (convex objective), the
    // damping handles a feature that never varies in the data.
    const Weights step = (hess + 1e-9 * Hessian::Identity()).ldlt().solve(-grad);
    double t = 1.0, f_new = f;
    Weights w_new = w;
    for (int halving = 0; halving < 30; ++halving, t *= 0.5) {
      w_new = w + t * step;
      f_new = Objective(samples, w_new, o, nullptr, nullptr);
      if (f_new <= f) break;
    }
    if (!(f_new <= f)) {  // no descent: at the optimum to machine precision
      rep.converged = grad.norm() < 1e-6;
      break;
    }
    const double gain = f - f_new;
    w = w_new;
    f = Objective(samples, w, o, &grad, &hess);
    if (gain < o.tolerance) {
      rep.converged = true;
      ++rep.iterations;
      break;
    }
  }
  rep.nll_after = f;
  if (report) *report = rep;
  return w;
}

}  // namespace

Weights FitSigmaWeights(const std::vector<SigmaSample>& samples, const SigmaFitOptions& o,
                        SigmaFitReport* report) {
  o.Check();
  if (o.student_nu == 0.0 || samples.empty()) return FitGaussian(samples, o, report);
  SigmaFitReport rep;
  rep.samples = static_cast<int>(samples.size());
  Weights w = Weights::Zero();
  rep.nll_before = StudentNll(samples, w, o);
  std::vector<SigmaSample> weighted = samples;
  for (rep.iterations = 1; rep.iterations <= o.max_em_iterations; ++rep.iterations) {
    for (size_t i = 0; i < samples.size(); ++i) {
      const double r = std::max(samples[i].z2, o.min_z2) * std::exp(-w.dot(samples[i].features));
      weighted[i].z2 = (o.student_nu + 1.0) / (o.student_nu + r) * samples[i].z2;
    }
    const Weights next = FitGaussian(weighted, o, nullptr);
    const double change = (next - w).cwiseAbs().maxCoeff();
    w = next;
    if (change < 1e-7) {
      rep.converged = true;
      break;
    }
  }
  rep.iterations = std::min(rep.iterations, o.max_em_iterations);
  rep.nll_after = StudentNll(samples, w, o);
  if (report) *report = rep;
  return w;
}

namespace {

// Mean negative log-likelihood of alpha's and beta's samples under the correction with floor c:
// each sample's variance, in units of its first-order sigma^2, is s^2 + (floor / sigma)^2.
double FloorNll(SigmaCorrection c, double floor_c,
                const std::array<const std::vector<SigmaSample>*, 2>& samples,
                const SigmaFitOptions& o) {
  c.translation_floor = floor_c;
  double sum = 0.0;
  size_t n = 0;
  for (int k = 0; k < 2; ++k) {
    for (const SigmaSample& s : *samples[k]) {
      std::array<SigmaFeatures, kNumPoseParams> f;
      f.fill(s.features);
      sum += SampleNll(2.0 * std::log(c.SigmaScale(f, s.parallax_snr)[k]), s.z2, o);
      ++n;
    }
  }
  return n == 0 ? 0.0 : sum / static_cast<double>(n);
}

}  // namespace

double FitTranslationFloor(const SigmaCorrection& c, const std::vector<SigmaSample>& alpha,
                           const std::vector<SigmaSample>& beta, const SigmaFitOptions& o,
                           SigmaFitReport* report) {
  o.Check();
  const std::array<const std::vector<SigmaSample>*, 2> samples = {&alpha, &beta};
  const auto nll = [&](double log10_c) { return FloorNll(c, std::pow(10.0, log10_c), samples, o); };
  SigmaFitReport rep;
  rep.samples = static_cast<int>(alpha.size() + beta.size());
  rep.nll_before = FloorNll(c, 0.0, samples, o);
  constexpr double kLow = -4.0, kHigh = 2.0, kStep = 0.05;
  double best = kLow, best_nll = nll(kLow);
  for (double x = kLow + kStep; x <= kHigh + 1e-9; x += kStep) {
    const double f = nll(x);
    if (f < best_nll) best = x, best_nll = f;
  }
  // Golden section in the two grid cells around the best point.
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = best - kStep, b = best + kStep;
  double x1 = b - g * (b - a), x2 = a + g * (b - a), f1 = nll(x1), f2 = nll(x2);
  // 0.1 -> 1e-6 takes 24 steps of the golden ratio; the cap is only a guard.
  for (rep.iterations = 0; rep.iterations < 100 && b - a > 1e-6; ++rep.iterations) {
    if (f1 < f2) {
      b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = nll(x1);
    } else {
      a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = nll(x2);
    }
  }
  rep.converged = b - a <= 1e-6;
  const double refined = 0.5 * (a + b), refined_nll = nll(refined);
  if (refined_nll < best_nll) best = refined, best_nll = refined_nll;
  const double floor_c = best_nll < rep.nll_before ? std::pow(10.0, best) : 0.0;
  rep.nll_after = floor_c == 0.0 ? rep.nll_before : best_nll;
  if (report) *report = rep;
  return floor_c;
}

}  // namespace uafusion
