#include "uafusion/pipeline/geometric_pose.h"

#include <fmt/format.h>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "uafusion/estimators/consensus_significance.h"
#include "uafusion/estimators/homography.h"
#include "uafusion/geometry/triangulation.h"
#include "uafusion/pipeline/planar_model.h"
#include "uafusion/uncertainty/planar_pose_uncertainty.h"
#include "uafusion/util/enum_strings.h"
#include "uafusion/util/statistics.h"
#include "uafusion/util/timer.h"

namespace uafusion {

std::string ToString(GeometricStatus s) { return EnumToString(kGeometricStatusNames, s); }

std::string ToString(TwoViewConfiguration c) { return EnumToString(kTwoViewConfigurationNames, c); }

void GeometricPoseOptions::Check() const {
  ransac.Check();
  ba.Check();
  uncertainty.Check();
  if (reselect_iterations < 0)
    throw std::invalid_argument("GeometricPoseOptions: reselect_iterations < 0");
  if (!(reselect_sigmas > 0.0))
    throw std::invalid_argument("GeometricPoseOptions: reselect_sigmas <= 0");
  if (!(min_reselect_threshold_px > 0.0 && max_reselect_threshold_px >= min_reselect_threshold_px))
    throw std::invalid_argument("GeometricPoseOptions: bad re-selection threshold bounds");
  if (min_inliers < 6) throw std::invalid_argument("GeometricPoseOptions: min_inliers < 6");
  if (planar_test_iterations < 1)
    throw std::invalid_argument("GeometricPoseOptions: planar_test_iterations < 1");
  if (num_threads < 1) throw std::invalid_argument("GeometricPoseOptions: num_threads < 1");
  if (std::isnan(max_log10_nfa))
    throw std::invalid_argument("GeometricPoseOptions: max_log10_nfa is NaN");
  sigma_correction.Check();
}

GeometricPoseOptions WithPixelThresholdsScaled(const GeometricPoseOptions& options, double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale))
    throw std::invalid_argument("WithPixelThresholdsScaled: scale must be finite and positive");
  GeometricPoseOptions o = options;
  o.ransac.threshold_px *= scale;
  o.min_reselect_threshold_px *= scale;
  o.max_reselect_threshold_px *= scale;
  o.ba.loss_scale_px *= scale;
  return o;
}

namespace {

// Triangulates the masked matches; clears the mask of those behind a camera, unless their
// parallax is below noise_parallax_deg: then the data cannot tell in front from behind, and
// dropping them would select a translation by the noise (near pure rotation it halves the set).
std::vector<Eigen::Vector3d> TriangulateMasked(const Correspondences& m, const Camera& c0,
                                               const Camera& c1, const RelativePose& pose,
                                               double noise_parallax_deg, std::vector<bool>* mask,
                                               std::vector<double>* parallax) {
  std::vector<Eigen::Vector3d> pts;
  if (parallax) parallax->clear();
  for (size_t i = 0; i < m.size(); ++i) {
    if (!(*mask)[i]) continue;
    const auto X = TriangulatePointAnyDepth(pose, c0.Normalize(m.x0[i]), c1.Normalize(m.x1[i]));
    if (!X || (!X->in_front && X->parallax_deg >= noise_parallax_deg)) {
      (*mask)[i] = false;
      continue;
    }
    pts.push_back(X->X);
    if (parallax) parallax->push_back(X->parallax_deg);
  }
  return pts;
}

std::vector<double> ParallaxDeg(const RelativePose& pose,
                                const std::vector<Eigen::Vector3d>& points) {
  std::vector<double> out;
  for (const auto& X : points) out.push_back(ParallaxDeg(pose, X));
  return out;
}

int Count(const std::vector<bool>& m) {
  return static_cast<int>(std::count(m.begin(), m.end(), true));
}

// Parallax (degrees) below which a point behind a camera is kept: a reprojection threshold in
// pixels seen from the mean focal length of the two cameras. Zero unless keep_low_parallax_behind.
double NoiseParallaxDeg(const GeometricPoseOptions& o, double threshold_px, double focal) {
  const double keep = o.keep_low_parallax_behind ? 1.0 : 0.0;
  return keep * threshold_px / focal * 180.0 / M_PI;
}

double MeanFocal(const Camera& c0, const Camera& c1) {
  return 0.5 * (c0.MeanFocal() + c1.MeanFocal());
}

// Per-coordinate noise from a BA's cost: 4 residuals per point, 3 absorbed by the point, 5 by the
// pose.
double ResidualSigmaPx(const TwoViewBAResult& ba, int num_points) {
  return std::sqrt(2.0 * ba.report.final_cost / std::max(1, num_points - 5));
}

// A planar scene has two essential matrices that fit equally up to noise (the two physical
// decompositions of the homography), and RANSAC picks either. Refine every decomposition on the
// same inliers; returns the best BA if one fits better than `current`.
std::optional<TwoViewBAResult> BestPlanarAlternative(
    const Correspondences& inliers, const Camera& c0, const Camera& c1, const Eigen::Matrix3d& H_px,
    const TwoViewBAResult& current, double noise_parallax_deg, const TwoViewBAOptions& ba_options) {
  std::optional<TwoViewBAResult> best;
  double best_cost = current.report.final_cost;
  const RelativePose cur = PoseFromTheta(current.theta);
  for (const RelativePose& cand : HomographyDecompositions(H_px, c0, c1)) {
    if (RotationErrorDeg(cand.R, cur.R) < 0.5 && cand.t.dot(cur.t) > 0.99)
      continue;  // the current one
    std::vector<bool> mask(inliers.size(), true);
    const std::vector<Eigen::Vector3d> pts =
        TriangulateMasked(inliers, c0, c1, cand, noise_parallax_deg, &mask, nullptr);
    if (Count(mask) != static_cast<int>(inliers.size()))
      continue;  // compare costs on the same points
    TwoViewBAResult ba = RefineTwoView(inliers, c0, c1, ThetaFromPose(cand), pts, ba_options);
    if (ba.report.converged && ba.report.final_cost < best_cost) {
      best_cost = ba.report.final_cost;
      best = std::move(ba);
    }
  }
  return best;
}

// Ceres' IsSolutionUsable: a BA stopped by its iteration cap still lowered the cost from where
// it started, and its sigma (from the Jacobian there) says how well the pose is known.
bool UsableBa(const TwoViewBAReport& r, const GeometricPoseOptions& o) {
  return r.converged || (!o.unconverged_ba_fails && r.termination == "NO_CONVERGENCE" &&
                         std::isfinite(r.final_cost));
}

// The refinement's working state: the inlier set, the pose, and the last BA on exactly that set.
struct Refinement {
  std::vector<bool> mask;
  RelativePose pose;
  PoseVector theta;
  TwoViewBAResult ba;
  std::vector<double> parallax;  // of the last triangulation, one per point of ba
  double noise_parallax_deg = 0.0;
  bool planar_alternative_taken = false;
  int rounds = 0;
};

// On a plane RANSAC's E may be the wrong twin, and re-selecting from it gathers matches that fit
// the wrong one: settle the twin on RANSAC's own inliers first.
void SettlePlanarTwin(const Correspondences& matches, const Camera& c0, const Camera& c1,
                      const GeometricPoseOptions& o, Refinement* s) {
  std::vector<bool> m0 = s->mask;
  const std::vector<Eigen::Vector3d> pts =
      TriangulateMasked(matches, c0, c1, s->pose, s->noise_parallax_deg, &m0, nullptr);
  Eigen::Matrix3d H0 = Eigen::Matrix3d::Identity();
  const double thr0 = std::max(o.min_reselect_threshold_px, std::sqrt(2.0) * o.ransac.threshold_px);
  if (Count(m0) < o.min_inliers ||
      HomographyInlierRatio(matches, m0, thr0, &H0, o.planar_test_iterations) < o.planar_h_ratio)
    return;
  const Correspondences in0 = matches.Select(m0);
  const TwoViewBAResult ba0 = RefineTwoView(in0, c0, c1, s->theta, pts, o.ba);
  const auto alt = BestPlanarAlternative(in0, c0, c1, H0, ba0, s->noise_parallax_deg, o.ba);
  s->theta = alt ? alt->theta : ba0.theta;
  s->pose = PoseFromTheta(s->theta);
  s->planar_alternative_taken = alt.has_value();
}

// RANSAC's fixed threshold both drops true inliers and keeps outliers: alternate BA with
// re-selection of every match within reselect_sigmas of the noise the BA residuals show, until the
// set is stable. On return s->ba ran on exactly the points of s->mask (the loop stops before
// changing the mask after a BA). With keep_last_valid_round, a re-selection that ends with too
// few inliers or a BA that did not converge gives back the last round that had neither: once a
// round succeeded, re-selection cannot turn the pair into a failure.
void ReselectAndRefine(const Correspondences& matches, const Camera& c0, const Camera& c1,
                       const GeometricPoseOptions& o, Refinement* s) {
  const double focal = MeanFocal(c0, c1);
  std::optional<Refinement> last_valid;
  bool valid = false;
  for (int round = 0; round <= o.reselect_iterations; ++round) {
    const std::vector<Eigen::Vector3d> pts =
        TriangulateMasked(matches, c0, c1, s->pose, s->noise_parallax_deg, &s->mask, &s->parallax);
    valid = false;
    if (Count(s->mask) < o.min_inliers) break;
    s->ba = RefineTwoView(matches.Select(s->mask), c0, c1, s->theta, pts, o.ba);
    s->theta = s->ba.theta;
    s->pose = PoseFromTheta(s->theta);
    s->rounds = round;
    valid = UsableBa(s->ba.report, o);
    if (o.keep_last_valid_round && valid) last_valid = *s;
    if (round == o.reselect_iterations) break;
    const int n = Count(s->mask);
    const double thr = std::clamp(o.reselect_sigmas * ResidualSigmaPx(s->ba, n),
                                  o.min_reselect_threshold_px, o.max_reselect_threshold_px);
    s->noise_parallax_deg = NoiseParallaxDeg(o, thr, focal);
    const std::vector<double> d = SampsonDistancesPx(matches, c0, c1, s->pose);
    std::vector<bool> next(matches.size());
    for (size_t i = 0; i < matches.size(); ++i) next[i] = d[i] < thr;
    int changed = 0;
    for (size_t i = 0; i < matches.size(); ++i) changed += next[i] != s->mask[i];
    if (changed <= o.reselect_stable_fraction * n) break;
    s->mask = next;
  }
  if (!valid && last_valid) {
    const int rounds = s->rounds;
    *s = std::move(*last_valid);
    s->rounds = rounds;
  }
}

// Copies the refinement into the result; false (with the status) when too few inliers remain.
bool TakeRefinement(const Refinement& s, const GeometricPoseOptions& o, GeometricPoseResult* res) {
  const int n_in = Count(s.mask);
  res->planar_alternative_taken = s.planar_alternative_taken;
  res->reselect_rounds = s.rounds;
  if (n_in < o.min_inliers || s.ba.points.size() != static_cast<size_t>(n_in)) {
    res->status = GeometricStatus::kTooFewInliers;
    res->message = "too few inliers after RANSAC and cheirality (" + std::to_string(n_in) +
                   ", need " + std::to_string(o.min_inliers) + ")";
    return false;
  }
  res->ba_report = s.ba.report;
  res->theta = s.theta;
  res->pose = s.pose;
  res->points = s.ba.points;
  res->inlier_mask = s.mask;
  res->num_inliers = n_in;
  res->inlier_sigma_px = ResidualSigmaPx(s.ba, n_in);
  return true;
}

// A plane (or a pure rotation: every point on the plane at infinity) fits one homography. Measures
// the H inlier ratio on the final inliers and, on a plane, refines the homography's other
// decompositions too, since RANSAC's E may be the wrong twin. Returns the homography and its
// threshold.
struct PlaneCheck {
  Eigen::Matrix3d H_px = Eigen::Matrix3d::Identity();  // image 0 to image 1, pixels
  double threshold_px = 0.0;                           // of transfer error
};
PlaneCheck CheckPlanarAtTheEnd(const Correspondences& matches, const Camera& c0, const Camera& c1,
                               const GeometricPoseOptions& o, const TwoViewBAResult& ba,
                               GeometricPoseResult* res) {
  // Transfer error x1 - H x0 carries the noise of both images: sqrt(2) sigma per coordinate.
  const double h_threshold = std::max(o.min_reselect_threshold_px,
                                      o.reselect_sigmas * std::sqrt(2.0) * res->inlier_sigma_px);
  PlaneCheck check;
  check.threshold_px = h_threshold;
  Eigen::Matrix3d& H = check.H_px;
  res->h_ratio = HomographyInlierRatio(matches, res->inlier_mask, h_threshold, &H);
  if (res->h_ratio < o.planar_h_ratio || !o.resolve_planar_ambiguity) return check;
  const Timer timer;
  const double noise_parallax_deg =
      NoiseParallaxDeg(o, o.reselect_sigmas * res->inlier_sigma_px, MeanFocal(c0, c1));
  const auto alt = BestPlanarAlternative(matches.Select(res->inlier_mask), c0, c1, H, ba,
                                         noise_parallax_deg, o.ba);
  if (alt) {
    res->planar_alternative_taken = true;  // (also set when the twin was settled before)
    res->ba_report = alt->report;
    res->theta = alt->theta;
    res->pose = PoseFromTheta(alt->theta);
    res->points = alt->points;
    res->median_parallax_deg = MedianHigh(ParallaxDeg(res->pose, res->points));
  }
  res->timings.refine_ms += timer.ElapsedMs();
  return check;
}

// COLMAP-style: low parallax first (a pure rotation also fits a homography), then planar.
TwoViewConfiguration ClassifyConfiguration(const GeometricPoseResult& r,
                                           const GeometricPoseOptions& o) {
  if (r.median_parallax_deg < o.low_parallax_deg) return TwoViewConfiguration::kLowParallax;
  if (r.h_ratio >= o.planar_h_ratio) return TwoViewConfiguration::kPlanar;
  return TwoViewConfiguration::kGeneral;
}

GeometricPoseResult Failure(GeometricPoseResult res, GeometricStatus status, std::string message) {
  res.status = status;
  res.message = std::move(message);
  return res;
}

// The a-contrario test of the final pose over every match: a consensus that chance gives as
// often (few inliers among few matches) is not a pose. Sets res->log10_nfa (also with the test
// off); false with the failure's status and message.
bool SignificantConsensus(const Correspondences& matches, const Camera& c0, const Camera& c1,
                          const GeometricPoseOptions& o, GeometricPoseResult* res) {
  const ConsensusSignificance s = EpipolarConsensusSignificance(matches, c0, c1, res->pose);
  res->log10_nfa = s.log10_nfa;
  if (s.log10_nfa < o.max_log10_nfa || o.max_log10_nfa >= GeometricPoseOptions::kNoSignificanceTest)
    return true;
  res->status = GeometricStatus::kTooFewInliers;
  res->message = fmt::format(
      "too few inliers to tell from chance: the best consensus, {} of {} matches within {:.2f} "
      "px, has an a-contrario NFA of 10^{:.1f} (need below 10^{:g})",
      s.num_inliers, matches.size(), s.threshold_px, s.log10_nfa, o.max_log10_nfa);
  return false;
}

}  // namespace

GeometricPoseResult EstimateGeometricPose(const Correspondences& matches, const Camera& camera0,
                                          const Camera& camera1,
                                          const GeometricPoseOptions& options) {
  options.Check();
  camera0.Check();
  camera1.Check();
  GeometricPoseResult res;
  res.num_matches = static_cast<int>(matches.size());
  if (matches.size() < 5) {  // RANSAC does not run: its report is the configuration alone
    res.ransac_report = EssentialRansacReport::Configured(options.ransac);
    return Failure(res, GeometricStatus::kTooFewMatches,
                   "fewer than 5 matches (" + std::to_string(matches.size()) + ")");
  }

  Timer timer;
  const EssentialRansacResult ransac =
      EstimateEssentialRansac(matches, camera0, camera1, options.ransac);
  res.timings.ransac_ms = timer.ElapsedMs();
  res.ransac_report = ransac.report;
  if (!ransac.success) return Failure(res, GeometricStatus::kRansacFailed, ransac.message);
  res.ransac_pose = ransac.pose;
  res.num_ransac_inliers = ransac.num_inliers;

  timer.Restart();
  Refinement s;
  s.mask = ransac.inlier_mask;
  s.pose = ransac.pose;
  s.theta = ThetaFromPose(s.pose);
  s.noise_parallax_deg =
      NoiseParallaxDeg(options, options.ransac.threshold_px, MeanFocal(camera0, camera1));
  if (options.resolve_planar_ambiguity) SettlePlanarTwin(matches, camera0, camera1, options, &s);
  ReselectAndRefine(matches, camera0, camera1, options, &s);
  const bool enough = TakeRefinement(s, options, &res);
  res.timings.refine_ms = timer.ElapsedMs();
  if (!enough) return res;
  if (!UsableBa(s.ba.report, options))
    return Failure(res, GeometricStatus::kBaNotConverged,
                   "bundle adjustment did not converge (" + s.ba.report.termination + " after " +
                       std::to_string(s.ba.report.iterations) + " iterations)");

  res.median_parallax_deg = MedianHigh(s.parallax);
  const PlaneCheck plane = CheckPlanarAtTheEnd(matches, camera0, camera1, options, s.ba, &res);
  res.configuration = ClassifyConfiguration(res, options);
  timer.Restart();
  const std::optional<PlanarSelection> planar =
      SelectPlanarModel(matches, camera0, camera1, plane.H_px, plane.threshold_px, options, &res);
  if (planar) {  // the free-point fit's parallax may have been the wrong one's
    res.median_parallax_deg = MedianHigh(ParallaxDeg(res.pose, res.points));
    res.configuration = ClassifyConfiguration(res, options);
  }
  res.timings.refine_ms += timer.ElapsedMs();
  // Never a silent NaN: a pose that is not finite is a failure, whatever made it.
  if (!res.theta.allFinite() || !res.pose.t.allFinite())
    return Failure(res, GeometricStatus::kBaNotConverged,
                   "the refined pose is not finite (degenerate input: check K and the matches)");
  if (!SignificantConsensus(matches, camera0, camera1, options, &res)) return res;

  timer.Restart();
  const Correspondences inliers = matches.Select(res.inlier_mask);
  res.uncertainty = res.planar_model_taken
                        ? ComputePlanarPoseUncertainty(inliers, camera0, camera1, res.theta,
                                                       res.plane, res.points, options.uncertainty)
                        : ComputePoseUncertainty(inliers, camera0, camera1, res.theta, res.points,
                                                 options.uncertainty);
  if (planar && res.uncertainty.valid) {
    res.minima = MixtureOfMinima(res.theta, res.uncertainty.covariance, planar->best_cost,
                                 planar->best_selection_cost, planar->other_minima,
                                 res.inlier_sigma_px * res.inlier_sigma_px);
    res.uncertainty = WidenByMixture(res.uncertainty, res.minima);
    if (res.minima.size() < 2) res.minima.clear();
  }
  res.timings.uncertainty_ms = timer.ElapsedMs();
  res.parallax_snr =
      ParallaxSnr(res.median_parallax_deg, res.inlier_sigma_px, MeanFocal(camera0, camera1));
  ApplySigmaCorrection(options.sigma_correction, &res);
  res.status = GeometricStatus::kSuccess;
  return res;
}

}  // namespace uafusion
