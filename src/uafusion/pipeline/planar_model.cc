#include "uafusion/pipeline/planar_model.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>

#include "uafusion/estimators/essential_ransac.h"
#include "uafusion/estimators/homography.h"
#include "uafusion/geometry/triangulation.h"
#include "uafusion/refine/planar_two_view_ba.h"
#include "uafusion/refine/two_view_ba.h"
#include "uafusion/uncertainty/planar_pose_uncertainty.h"
#include "uafusion/util/parallel_for.h"
#include "uafusion/util/statistics.h"

namespace uafusion {

namespace {

constexpr int kFreePointDimension = 3, kFreePointParameters = kNumPoseParams;
constexpr int kPlaneDimension = 2, kPlaneParameters = kNumPoseParams + 3;
// Points of a plane are in front of both cameras or behind together; this share behind (the
// noise near the plane's horizon) still counts as in front.
constexpr double kMaxShareBehind = 0.01;
// Two fits whose parameters differ by less than this (radians) found the same minimum.
constexpr double kSameMinimumRad = 1e-4;
// A minimum whose likelihood relative to the best is above this is one the data allow.
constexpr double kLikelyMinimumWeight = 0.01;

// A minimum of the plane model, scored on every final inlier.
struct PlaneMinimum {
  PlanarBAResult fit;
  double cost = 0.0;  // the plane BA's cost on the plane's points plus OffPlaneCost, px^2
};

// Half the capped squared Sampson distances, under a pose, of the final inliers off the plane:
// their cost as free points. The plane's points cannot tell its twin minima apart; points off
// it can. The cap is GRIC's for the free-point model (2 sigma^2), so an outlier among them costs
// every minimum alike.
double OffPlaneCost(const Correspondences& off_plane, const Camera& c0, const Camera& c1,
                    const RelativePose& pose, double sigma2) {
  double cost = 0.0;
  for (double d : SampsonDistancesPx(off_plane, c0, c1, pose))
    cost += 0.5 * std::min(d * d, 2.0 * sigma2);
  return cost;
}

// The plane model on the plane's points, started from `current` and from each decomposition of
// H (the two physical ones and their mirror images): every distinct minimum with the plane in
// front of both cameras, the lowest cost (off-plane points included) first. The fits are
// independent and run on up to num_threads threads; they are taken in the order of their starts,
// so the minima do not depend on the thread count.
std::vector<PlaneMinimum> PlanarMinima(const Correspondences& on_plane,
                                       const Correspondences& off_plane, const Camera& c0,
                                       const Camera& c1, const Eigen::Matrix3d& H_px,
                                       const RelativePose& current, double sigma2,
                                       const TwoViewBAOptions& ba_options, int num_threads) {
  std::vector<RelativePose> starts = HomographyDecompositions(H_px, c0, c1);
  starts.insert(starts.begin(), current);
  std::vector<std::optional<PlanarBAResult>> fits(starts.size());
  ParallelFor(static_cast<int64_t>(starts.size()), num_threads, [&](int64_t k) {
    const RelativePose& start = starts[static_cast<size_t>(k)];
    const std::optional<Eigen::Vector3d> plane = PlaneFromPose(on_plane, c0, c1, start);
    if (plane)
      fits[static_cast<size_t>(k)] =
          RefinePlanarTwoView(on_plane, c0, c1, ThetaFromPose(start), *plane, ba_options);
  });
  std::vector<PlaneMinimum> minima;
  for (std::optional<PlanarBAResult>& found : fits) {
    if (!found) continue;
    PlanarBAResult& fit = *found;
    if (!fit.report.converged || fit.num_behind > kMaxShareBehind * on_plane.size()) continue;
    const bool seen = std::any_of(minima.begin(), minima.end(), [&](const PlaneMinimum& m) {
      return ThetaDifference(m.fit.theta, fit.theta).norm() < kSameMinimumRad;
    });
    if (seen) continue;
    const double cost =
        fit.report.final_cost + OffPlaneCost(off_plane, c0, c1, PoseFromTheta(fit.theta), sigma2);
    minima.push_back({std::move(fit), cost});
  }
  std::sort(minima.begin(), minima.end(),
            [](const PlaneMinimum& a, const PlaneMinimum& b) { return a.cost < b.cost; });
  return minima;
}

// The median triangulation angle (degrees) of a plane model's points.
double MedianParallaxDeg(const PlanarBAResult& fit) {
  const RelativePose pose = PoseFromTheta(fit.theta);
  std::vector<double> angles;
  angles.reserve(fit.points.size());
  for (const Eigen::Vector3d& X : fit.points) angles.push_back(ParallaxDeg(pose, X));
  return angles.empty() ? 0.0 : MedianHigh(angles);
}

// Whether some minimum the data allow (likelihood relative to the best, minima.front(), above
// kLikelyMinimumWeight) has a median parallax of at least min_parallax_deg.
bool AnyLikelyMinimumHasParallax(const std::vector<PlaneMinimum>& minima, double sigma2,
                                 double min_parallax_deg) {
  for (const PlaneMinimum& m : minima) {
    const double gap = m.cost - minima.front().cost;
    if (std::exp(-gap / sigma2) > kLikelyMinimumWeight &&
        MedianParallaxDeg(m.fit) >= min_parallax_deg)
      return true;
  }
  return false;
}

}  // namespace

double Gric(const std::vector<Eigen::Vector4d>& residuals, double sigma2, int dimension,
            int parameters) {
  constexpr double r = 4.0, lambda3 = 2.0;
  const double n = static_cast<double>(residuals.size());
  double rho = 0.0;
  for (const Eigen::Vector4d& e : residuals)
    rho += std::min(e.squaredNorm() / sigma2, lambda3 * (r - dimension));
  return rho + std::log(r) * dimension * n + std::log(r * n) * parameters;
}

std::optional<PlanarSelection> SelectPlanarModel(const Correspondences& matches,
                                                 const Camera& camera0, const Camera& camera1,
                                                 const Eigen::Matrix3d& H_px, double h_threshold_px,
                                                 const GeometricPoseOptions& options,
                                                 GeometricPoseResult* res) {
  const bool low_parallax = res->configuration == TwoViewConfiguration::kLowParallax &&
                            res->h_ratio >= options.planar_h_ratio;
  const bool one_homography = res->configuration == TwoViewConfiguration::kPlanar || low_parallax;
  if (!options.planar_model || !one_homography) return std::nullopt;
  const double sigma2 = res->inlier_sigma_px * res->inlier_sigma_px;
  const std::vector<bool> plane_mask =
      HomographyInlierMask(matches, res->inlier_mask, H_px, h_threshold_px);
  std::vector<bool> off_mask = res->inlier_mask;
  for (size_t i = 0; i < off_mask.size(); ++i) off_mask[i] = off_mask[i] && !plane_mask[i];
  const Correspondences on_plane = matches.Select(plane_mask);
  if (!(sigma2 > 0.0) || static_cast<int>(on_plane.size()) < options.min_inliers)
    return std::nullopt;
  const std::vector<PlaneMinimum> minima =
      PlanarMinima(on_plane, matches.Select(off_mask), camera0, camera1, H_px, res->pose, sigma2,
                   options.ba, options.num_threads);
  if (minima.empty()) return std::nullopt;
  const PlanarBAResult& best = minima.front().fit;
  // Low parallax with one homography: a near-pure rotation (the plane at infinity), or a plane
  // whose free-point fit collapsed onto a near-rotation. Only in the second case is the plane
  // model the right one, and then one of its minima that fits about as well (the twin, often)
  // has the parallax of a configuration that is not low-parallax.
  if (low_parallax && !AnyLikelyMinimumHasParallax(minima, sigma2, options.low_parallax_deg))
    return std::nullopt;
  const Correspondences inliers = matches.Select(res->inlier_mask);
  res->gric_general =
      Gric(ReprojectionResiduals(inliers, camera0, camera1, res->theta, res->points), sigma2,
           kFreePointDimension, kFreePointParameters);
  // The final inliers off the plane are outliers to the plane model: they cost it the cap.
  std::vector<Eigen::Vector4d> plane_residuals =
      ReprojectionResiduals(on_plane, camera0, camera1, best.theta, best.points);
  plane_residuals.resize(inliers.size(), Eigen::Vector4d::Constant(1e3));
  res->gric_planar = Gric(plane_residuals, sigma2, kPlaneDimension, kPlaneParameters);
  if (!(res->gric_planar < res->gric_general)) return std::nullopt;

  res->planar_model_taken = true;
  res->inlier_mask = plane_mask;
  res->num_inliers = static_cast<int>(on_plane.size());
  res->theta = best.theta;
  res->pose = PoseFromTheta(best.theta);
  res->points = best.points;
  res->plane = best.plane;
  res->ba_report = best.report;
  res->inlier_sigma_px = std::sqrt(2.0 * best.report.final_cost / (2.0 * on_plane.size() - 8.0));
  // The points off the plane chose the best minimum, but they weigh the minima only on the
  // plane's points: where the plane cannot tell its twin apart, the sigma spans both, so a few
  // structured outliers off the plane cannot make a wrong twin look certain.
  PlanarSelection selection;
  selection.best_cost = best.report.final_cost;
  selection.best_selection_cost = minima.front().cost;
  for (size_t j = 1; j < minima.size(); ++j) {
    const PlanarBAResult& m = minima[j].fit;
    const PoseUncertainty u = ComputePlanarPoseUncertainty(on_plane, camera0, camera1, m.theta,
                                                           m.plane, m.points, options.uncertainty);
    if (u.valid)
      selection.other_minima.push_back({m.theta, u.covariance, m.report.final_cost, minima[j].cost});
  }
  return selection;
}

}  // namespace uafusion
