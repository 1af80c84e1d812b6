// A learned correction of the geometric uncertainty: the first-order sigma of the BA optimum
// (uncertainty/pose_uncertainty.h) is honest on well-conditioned problems, and far too small where
// the cost valley is not quadratic (planar scenes and their twin, near-pure rotation), with few
// inliers, or when the inlier set was chosen wrongly. This model scales each parameter's sigma by
// a factor that the solver's own statistics predict:
//
//   sigma'_k = s_k * sigma_k,   log s_k^2 = w_k . f
//
// with f the features below (the first-order log sigma_k among them). The weights are fitted by
// maximum likelihood on seeded generated problems with ground truth (`uafusion fit-sigma`). The
// errors are not Gaussian: most are near the first-order prediction and a few are gross (a wrong
// inlier set, the planar twin), so a Gaussian fit inflates every sigma to cover those few (on
// generated problems: 88-91% within 1 sigma, median z^2 0.00-0.04). The fit is therefore of a
// Student-t with nu degrees of freedom and scale sigma_k s_k (EM: each step a weighted Gaussian
// fit, convex in w, by Newton's method), and sigma' is that scale; with nu = 5 a t has 64%
// within 1.0 scale and 90% within 2. The information S becomes D^-1 S D^-1 with D = diag(s), so
// correlations are kept.
//
// The translation direction (alpha, beta) has, besides, a floor that no factor on the first-order
// sigma gives: where each point's parallax is within a few noise angles (near-pure rotation), the
// BA's per-point depths are nuisance parameters that each see too little signal, so the MLE of the
// direction is off by an error that does not average away over the points (the Neyman-Scott
// problem); its first-order sigma shrinks as 1 / sqrt(n) all the same. Its order is the second-
// order bias, (noise / signal)^2, so with rho the parallax SNR (median inlier parallax over the
// per-coordinate noise angle sigma_px / f):
//
//   sigma'_k^2 = (s_k sigma_k)^2 + sigma_floor^2,   sigma_floor = min(max, c / rho^2)  (k = alpha,
//   beta)
//
// with c fitted by the same Student-t likelihood (`fit-sigma`). At a parallax of 20 noise angles
// (forward motion on the point-noise benchmark) the floor is c / 400 rad; at 1.5 (near-pure
// rotation) it is c / 2.25 rad.
#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "uafusion/estimators/essential_ransac.h"
#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

struct GeometricPoseResult;

// The features, in this order (each dimensionless and of order 1):
//   bias, planar, low_parallax (the configuration, 0/1), h_ratio, log parallax (median, degrees),
//   log inliers, inlier share (of the matches), log residual sigma (px), log10 condition number /
//   4, planar alternative taken (0/1), log(1 + RANSAC-to-final rotation change, degrees),
//   log(1 + RANSAC-to-final translation change, degrees), RANSAC inliers / final inliers,
//   log first-order sigma_k (radians; this parameter's own).
inline constexpr int kSigmaFeatures = 14;
using SigmaFeatures = Eigen::Matrix<double, kSigmaFeatures, 1>;
// The names of the features, for reports and the JSON file.
const std::vector<std::string>& SigmaFeatureNames();

// The features of one parameter k of a successful result (first-order uncertainty).
SigmaFeatures GeometricSigmaFeatures(const GeometricPoseResult& result, int k);

// rho = median inlier parallax / (inlier_sigma_px / f), the parallax in noise angles; +inf for
// noise-free residuals.
double ParallaxSnr(double median_parallax_deg, double inlier_sigma_px, double focal_px);

struct SigmaCorrection {
  // Row k: the weights of parameter k's log s_k^2. All zero: no correction (s = 1).
  Eigen::Matrix<double, kNumPoseParams, kSigmaFeatures> weights =
      Eigen::Matrix<double, kNumPoseParams, kSigmaFeatures>::Zero();
  double max_log_scale = 9.2;  // |log s_k^2| is clamped to this (a factor of 100 in sigma): the
                               // features of an input unlike the fitting data cannot explode it
  std::string source;          // what it was fitted on (generator seed, count)
  std::string file;            // the file it was read from (empty: made in code, or none)
  std::string sha256;          // that file's checksum, which names its content (empty: not read)
  int fit_samples = 0;         // successful problems in the fit
  bool scale_by_residual_variance = true;  // the first-order sigma it was fitted on
  std::string ransac;  // the RANSAC whose poses it was fitted on (its --ransac name); empty: not
                       // recorded (files from before the field)
  // The direction's floor: c of c / rho^2, radians (0: none, as in files from before it), and its
  // cap in radians (a direction that is not observed at all is off by about that much).
  double translation_floor = 0.0;
  double max_translation_floor = 1.0;

  bool empty() const { return weights.isZero(0.0) && translation_floor == 0.0; }
  // How results name it: its file, else (made in code) its source; empty when empty().
  std::string Name() const { return empty() ? std::string() : file.empty() ? source : file; }
  // s_k per parameter for a successful result (ones when empty, and for the plane model's).
  PoseVector SigmaScale(const GeometricPoseResult& result) const;
  // ... from the features of each parameter and the parallax SNR rho (ParallaxSnr).
  PoseVector SigmaScale(const std::array<SigmaFeatures, kNumPoseParams>& features,
                        double parallax_snr) const;
  // The floor on alpha's and beta's sigma at that SNR, radians (0 without one).
  double TranslationFloor(double parallax_snr) const;
  void Check() const;  // throws std::invalid_argument on a non-finite weight, a bad clamp or floor
};

// Empty when `correction` suits a pipeline that runs `ransac` (or says nothing of its RANSAC);
// else one line that says its sigma may be off there and how to fit one that suits. The factors
// were fitted on one RANSAC's poses, and another RANSAC leaves other inlier sets and errors.
std::string SigmaCorrectionRansacMismatch(const SigmaCorrection& correction, RansacMethod ransac);

// Empty when `correction` was fitted on the sigma a run with `unscaled` gives (scaled by the
// residual variance, or the paper's plain one); else why not, and the flag that mends it
// ("fitted on the scaled sigma; drop --unscaled"). Its factors are ratios to that sigma.
std::string SigmaCorrectionSigmaMismatch(const SigmaCorrection& correction, bool unscaled);

// Scales result->uncertainty (information, covariance, inverse variances) by the correction and
// records the factor in result->sigma_scale, and the correction in use in result->sigma_correction
// (its Name(), also where its factors are ones: the plane model's sigma). Scales nothing when the
// correction is empty or the result failed.
void ApplySigmaCorrection(const SigmaCorrection& correction, GeometricPoseResult* result);

// One labelled parameter for the fit: its features and z^2 = e^2 / sigma^2 (first-order sigma).
struct SigmaSample {
  SigmaFeatures features;
  double z2 = 0.0;
  double parallax_snr = std::numeric_limits<double>::infinity();  // rho (for the floor's fit)
};

struct SigmaFitOptions {
  double student_nu = 5.0;      // degrees of freedom of the error model (0: a Gaussian); 5 chosen
                                // on held-out generated problems over 1, 2, 3, 5 and Gaussian
  int max_em_iterations = 100;  // EM steps of the Student-t fit
  double ridge = 1e-3;       // L2 penalty per sample on the non-bias weights: keeps rare features
                             // (a configuration seen a few times) from fitting their noise
  int max_iterations = 50;   // Newton steps
  double tolerance = 1e-10;  // stop when the mean negative log-likelihood improves less
  double min_z2 = 1e-12;     // z^2 is floored here (a zero error has no log)
  void Check() const;
};

struct SigmaFitReport {
  int samples = 0;
  int iterations = 0;
  double nll_before = 0.0;  // mean negative log-likelihood per sample at w = 0 (up to a constant;
                            // of the Student-t, or of the Gaussian when nu = 0)
  double nll_after = 0.0;   // ... at the fitted w
  bool converged = false;
};

// Maximum likelihood weights for one parameter, with ridge / 2 |w without the bias|^2. Gaussian
// (nu = 0): minimizes mean 0.5 (w.f + z^2 exp(-w.f)) by damped Newton steps. Student-t: EM, each
// step that Gaussian fit on z^2 weighted by (nu + 1) / (nu + z^2 exp(-w.f)). Empty samples give
// zeros.
Eigen::Matrix<double, kSigmaFeatures, 1> FitSigmaWeights(const std::vector<SigmaSample>& samples,
                                                         const SigmaFitOptions& options,
                                                         SigmaFitReport* report);

// The floor's c by maximum likelihood (the error model of `options`) over alpha's and beta's
// samples, with the correction's weights held: the best of c = 0 and a grid on log10 c in
// [-4, 2], refined by golden section. report: nll_before at c = 0, nll_after at the result.
double FitTranslationFloor(const SigmaCorrection& correction, const std::vector<SigmaSample>& alpha,
                           const std::vector<SigmaSample>& beta, const SigmaFitOptions& options,
                           SigmaFitReport* report);

}  // namespace uafusion
