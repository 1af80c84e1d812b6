// The "old" solver of UA-Fusion on given correspondences: 5-point RANSAC, inlier re-selection,
// triangulation, two-view BA and the Schur-complement uncertainty.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "uafusion/estimators/essential_ransac.h"
#include "uafusion/features/correspondences.h"
#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/pipeline/sigma_correction.h"
#include "uafusion/refine/two_view_ba.h"
#include "uafusion/uncertainty/mode_mixture.h"
#include "uafusion/uncertainty/pose_uncertainty.h"
#include "uafusion/util/enum_strings.h"

namespace uafusion {

enum class GeometricStatus {
  kSuccess,
  kTooFewMatches,   // fewer than 5 correspondences in
  kRansacFailed,    // no essential matrix, or every hypothesis rejected
  kTooFewInliers,   // fewer than min_inliers survive re-selection and cheirality, or a
                    // consensus that chance explains (max_log10_nfa)
  kBaNotConverged,  // the BA failed (or, with unconverged_ba_fails, hit its iteration cap)
};
// The names in JSON and in the training cache's documentation; the cache stores the integer.
inline constexpr EnumTable<GeometricStatus, 5> kGeometricStatusNames = {
    {{GeometricStatus::kSuccess, "success"},
     {GeometricStatus::kTooFewMatches, "too_few_matches"},
     {GeometricStatus::kRansacFailed, "ransac_failed"},
     {GeometricStatus::kTooFewInliers, "too_few_inliers"},
     {GeometricStatus::kBaNotConverged, "ba_not_converged"}}};
std::string ToString(GeometricStatus status);

// COLMAP-style description of the two-view configuration.
enum class TwoViewConfiguration {
  kGeneral,      // enough parallax, not dominated by one plane
  kPlanar,       // most inliers fit one homography (h_ratio >= planar_h_ratio)
  kLowParallax,  // median triangulation angle below low_parallax_deg (near pure rotation)
  kUndefined,    // the solver failed
};
inline constexpr EnumTable<TwoViewConfiguration, 4> kTwoViewConfigurationNames = {
    {{TwoViewConfiguration::kGeneral, "general"},
     {TwoViewConfiguration::kPlanar, "planar"},
     {TwoViewConfiguration::kLowParallax, "low_parallax"},
     {TwoViewConfiguration::kUndefined, "undefined"}}};
std::string ToString(TwoViewConfiguration c);

struct GeometricPoseOptions {
  EssentialRansacOptions ransac;       // the 5-point RANSAC
  TwoViewBAOptions ba;                 // the bundle adjustment
  PoseUncertaintyOptions uncertainty;  // the Schur-complement uncertainty
  int reselect_iterations = 10;        // at most this many BA + inlier re-selection rounds after
                                       // RANSAC, stopping when the set is stable (0: off)
  double reselect_stable_fraction = 0.01;  // stop re-selecting when at most this share of the
                                           // inliers would change
  double reselect_sigmas = 3.0;            // keep matches within this many sigma (sigma from the
                                 // BA residuals); the paper's pipeline has no re-selection
  bool keep_last_valid_round = false;  // where re-selection ends with too few inliers or an
                                       // unconverged BA, give back the last round that had
                                       // neither. Off: on rendered pairs the poses it gives have
                                       // t 2-77 deg off (low parallax; docs/results.md)
  bool unconverged_ba_fails = false;   // a BA stopped by its iteration cap (Ceres' NO_CONVERGENCE,
                                       // which Ceres calls usable) fails the pair; off: its last
                                       // iterate is the pose, with its sigma (near-pure rotation,
                                       // where points drift off slowly: R known, t's sigma wide)
  double min_reselect_threshold_px = 0.5;  // the re-selection threshold never drops below this
  double max_reselect_threshold_px = 8.0;  // ... and never grows above this
  int min_inliers = 8;                     // fewer final inliers is a failure
  double max_log10_nfa = 0.0;  // a pose needs its consensus' a-contrario log10 NFA below this
                               // (estimators/consensus_significance.h); >= 1e9: no test
  static constexpr double kNoSignificanceTest = 1e9;  // max_log10_nfa from here on: no test
  // max_log10_nfa for real images with repeated texture, where wrong matches are not uniform:
  // fitted on the posed sequences (scripts/nfa_threshold.py; docs/results.md, "A stricter
  // threshold for real images"). Not the default: it also fails good poses among few matches.
  static constexpr double kStrictLog10Nfa = -4.0;
  double planar_h_ratio = 0.8;             // configuration: planar at or above this H inlier ratio
                                           // (COLMAP's max_H_inlier_ratio)
  int planar_test_iterations = 100;  // homography samples of the test whether RANSAC's inliers are
                                     // planar (before re-selection): a plane's 70-96% stop
                                     // OpenCV's rule at 0.99 within ~20; a general scene would
                                     // draw all 500 of the final h_ratio's for nothing
  double low_parallax_deg = 1.0;           // configuration: low parallax below this median angle
  bool keep_low_parallax_behind = false;   // keep points behind a camera whose parallax is
                                           // below the noise. Off: on planar scenes it admits
                                           // near-rotation fits with lower cost than the truth
  bool resolve_planar_ambiguity = true;    // planar: also refine the homography's other
                                           // decompositions and keep the best fit
  bool planar_model = true;  // planar configuration: also fit the plane model (2 degrees of
                             // freedom a point, refine/planar_two_view_ba.h) and keep it where
                             // Torr's GRIC prefers it to the free-point model. Off: the paper's
                             // free-point BA everywhere
  int num_threads = 1;       // threads for the planar configuration's independent fits (the plane
                             // model's starts); the pose does not depend on it
  SigmaCorrection sigma_correction;  // scales the first-order sigma by what the solver's
                                     // statistics predict (empty: the first-order sigma, the
                                     // paper's; `uafusion fit-sigma` makes one)

  void Check() const;
};

struct GeometricPoseTimings {
  double ransac_ms = 0.0;       // RANSAC and its cheirality test (recoverPose for OpenCV's)
  double refine_ms = 0.0;       // triangulation, BA and re-selection
  double uncertainty_ms = 0.0;  // Schur complement
  double total_ms() const { return ransac_ms + refine_ms + uncertainty_ms; }
};

struct GeometricPoseResult {
  GeometricStatus status = GeometricStatus::kRansacFailed;
  std::string message;                          // for a failure: why, in one line
  RelativePose pose;                            // cam1_from_cam0, unit t
  PoseVector theta = PoseVector::Zero();        // (alpha, beta, yaw, pitch, roll)
  PoseUncertainty uncertainty;                  // at the final BA optimum, with sigma_scale applied
  PoseVector sigma_scale = PoseVector::Ones();  // the SigmaCorrection's factor on each sigma
  std::string sigma_correction;                 // the correction in use (Name()); empty: none
  std::vector<bool> inlier_mask;                // over the input correspondences
  std::vector<Eigen::Vector3d> points;          // triangulated and refined inliers, camera 0 frame
  int num_matches = 0;                          // correspondences in
  int num_ransac_inliers = 0;                   // after RANSAC + cheirality
  int num_inliers = 0;                          // final, after re-selection
  int reselect_rounds = 0;                      // re-selection rounds run
  double inlier_sigma_px = 0.0;      // per-coordinate noise estimated from the final residuals
  double h_ratio = 0.0;              // homography inliers / final inliers
  double median_parallax_deg = 0.0;  // median triangulation angle of the inliers
  // That parallax in noise angles (ParallaxSnr; the sigma floor's rho). NaN: not computed.
  double parallax_snr = std::numeric_limits<double>::quiet_NaN();
  // The a-contrario significance (log10 NFA) of the final pose's consensus over every match.
  // NaN: the pair failed before the test; +inf: 5 matches or fewer, or no area to draw from.
  double log10_nfa = std::numeric_limits<double>::quiet_NaN();
  TwoViewConfiguration configuration = TwoViewConfiguration::kUndefined;
  bool planar_alternative_taken = false;  // a homography decomposition fit better than RANSAC's E
  bool planar_model_taken = false;  // pose, points and sigma are the plane model's (GRIC chose it)
  Eigen::Vector3d plane = Eigen::Vector3d::Zero();  // m (m . X = 1 in camera 0) of that model
  std::vector<WeightedMinimum> minima;  // that model's minima that are not negligible (the planar
                                        // twin), the reported pose first, each with its own
                                        // first-order covariance; empty with one minimum
  double gric_general = 0.0;            // GRIC of the free-point model on the final inliers (planar
                                        // configuration only; lower is better)
  double gric_planar = 0.0;             // ... of the plane model (0: not fitted)
  TwoViewBAReport ba_report;            // of the final BA
  RelativePose ransac_pose;             // RANSAC + its cheirality test, before any refinement
  EssentialRansacReport ransac_report;  // of the RANSAC stage (also where it failed)
  GeometricPoseTimings timings;

  bool ok() const { return status == GeometricStatus::kSuccess; }
};

// `options` with every pixel threshold (RANSAC's, the re-selection bounds, the BA's robust loss)
// multiplied by `scale`, the solver's pixels per pixel the thresholds are given in: for imported
// matches a user's thresholds are in original-image pixels, and SolveImagePair solves in resized
// ones (ImagePairResult::threshold_scale).
GeometricPoseOptions WithPixelThresholdsScaled(const GeometricPoseOptions& options, double scale);

GeometricPoseResult EstimateGeometricPose(const Correspondences& matches, const Camera& camera0,
                                          const Camera& camera1,
                                          const GeometricPoseOptions& options);

}  // namespace uafusion
