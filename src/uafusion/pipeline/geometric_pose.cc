#include "uafusion/pipeline/geometric_pose.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <opencv2/calib3d.hpp>
#include <stdexcept>

#include "uafusion/geometry/triangulation.h"

namespace uafusion {

std::string ToString(GeometricStatus s) {
  switch (s) {
    case GeometricStatus::kSuccess:
      return "success";
    case GeometricStatus::kTooFewMatches:
      return "too_few_matches";
    case GeometricStatus::kRansacFailed:
      return "ransac_failed";
    case GeometricStatus::kTooFewInliers:
      return "too_few_inliers";
    case GeometricStatus::kBaNotConverged:
      return "ba_not_converged";
  }
  return "?";
}

std::string ToString(TwoViewConfiguration c) {
  switch (c) {
    case TwoViewConfiguration::kGeneral:
      return "general";
    case TwoViewConfiguration::kPlanar:
      return "planar";
    case TwoViewConfiguration::kLowParallax:
      return "low_parallax";
    case TwoViewConfiguration::kUndefined:
      return "undefined";
  }
  return "?";
}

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
}

namespace {

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t k = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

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

double HomographyInlierRatio(const Correspondences& m, const std::vector<bool>& mask, double thr,
                             Eigen::Matrix3d* H_out) {
  std::vector<cv::Point2f> a, b;
  for (size_t i = 0; i < m.size(); ++i)
    if (mask[i]) {
      a.emplace_back(m.x0[i].x(), m.x0[i].y());
      b.emplace_back(m.x1[i].x(), m.x1[i].y());
    }
  if (a.size() < 4) return 0.0;
  cv::Mat hmask;
  const cv::Mat H = cv::findHomography(a, b, cv::RANSAC, thr, hmask, 500, 0.99);
  if (H.empty()) return 0.0;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) (*H_out)(r, k) = H.at<double>(r, k);
  return static_cast<double>(cv::countNonZero(hmask)) / a.size();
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

// A planar scene has two essential matrices that fit equally up to noise (the two physical
// decompositions of the homography), and RANSAC picks either. Refine every decomposition on the
// same inliers; returns the best BA if one fits better than `current`.
std::optional<TwoViewBAResult> BestPlanarAlternative(
    const Correspondences& inliers, const Camera& c0, const Camera& c1, const Eigen::Matrix3d& H_px,
    const TwoViewBAResult& current, double noise_parallax_deg, const TwoViewBAOptions& ba_options) {
  const Eigen::Matrix3d Hn = c1.K().inverse() * H_px * c0.K();
  cv::Mat Hcv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) Hcv.at<double>(r, k) = Hn(r, k);
  std::vector<cv::Mat> Rs, ts, ns;
  cv::decomposeHomographyMat(Hcv, cv::Mat::eye(3, 3, CV_64F), Rs, ts, ns);
  std::optional<TwoViewBAResult> best;
  double best_cost = current.report.final_cost;
  const RelativePose cur = PoseFromTheta(current.theta);
  for (size_t k = 0; k < Rs.size(); ++k) {
    RelativePose cand;
    for (int r = 0; r < 3; ++r) {
      for (int q = 0; q < 3; ++q) cand.R(r, q) = Rs[k].at<double>(r, q);
      cand.t[r] = ts[k].at<double>(r);
    }
    if (!(cand.t.norm() > 1e-9)) continue;
    cand.t.normalize();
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

}  // namespace

GeometricPoseResult EstimateGeometricPose(const Correspondences& matches, const Camera& camera0,
                                          const Camera& camera1,
                                          const GeometricPoseOptions& options) {
  options.Check();
  camera0.Check();
  camera1.Check();
  GeometricPoseResult res;
  res.num_matches = static_cast<int>(matches.size());
  if (matches.size() < 5) {
    res.status = GeometricStatus::kTooFewMatches;
    res.message = "fewer than 5 matches (" + std::to_string(matches.size()) + ")";
    return res;
  }

  auto t0 = Clock::now();
  const EssentialRansacResult ransac =
      EstimateEssentialRansac(matches, camera0, camera1, options.ransac);
  res.timings.ransac_ms = MsSince(t0);
  if (!ransac.success) {
    res.status = GeometricStatus::kRansacFailed;
    res.message = ransac.message;
    return res;
  }
  res.ransac_pose = ransac.pose;
  res.num_ransac_inliers = ransac.num_inliers;

  t0 = Clock::now();
  std::vector<bool> mask = ransac.inlier_mask;
  RelativePose pose = ransac.pose;
  PoseVector theta = ThetaFromPose(pose);
  TwoViewBAResult ba;
  std::vector<double> parallax;
  // RANSAC's fixed threshold both drops true inliers and keeps outliers; re-select with a
  // threshold from the noise level the BA residuals show, and refine again.
  const double focal = 0.5 * (camera0.MeanFocal() + camera1.MeanFocal());
  const double keep = options.keep_low_parallax_behind ? 1.0 : 0.0;
  double noise_parallax_deg = keep * options.ransac.threshold_px / focal * 180.0 / M_PI;
  // On a plane RANSAC's E may be the wrong twin, and re-selecting from it gathers matches that
  // fit the wrong one: settle the twin on RANSAC's own inliers first.
  if (options.resolve_planar_ambiguity) {
    std::vector<bool> m0 = mask;
    std::vector<Eigen::Vector3d> pts =
        TriangulateMasked(matches, camera0, camera1, pose, noise_parallax_deg, &m0, nullptr);
    Eigen::Matrix3d H0 = Eigen::Matrix3d::Identity();
    const double thr0 =
        std::max(options.min_reselect_threshold_px, std::sqrt(2.0) * options.ransac.threshold_px);
    if (Count(m0) >= options.min_inliers &&
        HomographyInlierRatio(matches, m0, thr0, &H0) >= options.planar_h_ratio) {
      const Correspondences in0 = matches.Select(m0);
      const TwoViewBAResult ba0 = RefineTwoView(in0, camera0, camera1, theta, pts, options.ba);
      auto alt =
          BestPlanarAlternative(in0, camera0, camera1, H0, ba0, noise_parallax_deg, options.ba);
      theta = alt ? alt->theta : ba0.theta;
      pose = PoseFromTheta(theta);
      res.planar_alternative_taken = alt.has_value();
    }
  }
  for (int round = 0; round <= options.reselect_iterations; ++round) {
    std::vector<Eigen::Vector3d> pts =
        TriangulateMasked(matches, camera0, camera1, pose, noise_parallax_deg, &mask, &parallax);
    if (Count(mask) < options.min_inliers) break;
    ba = RefineTwoView(matches.Select(mask), camera0, camera1, theta, pts, options.ba);
    theta = ba.theta;
    pose = PoseFromTheta(theta);
    res.reselect_rounds = round;
    if (round == options.reselect_iterations) break;
    // Per-coordinate sigma: 4 residuals per point, 3 absorbed by the point, 5 by the pose.
    const int n = Count(mask);
    const double sigma = std::sqrt(2.0 * ba.report.final_cost / std::max(1, n - 5));
    const double thr =
        std::clamp(options.reselect_sigmas * sigma, options.min_reselect_threshold_px,
                   options.max_reselect_threshold_px);
    noise_parallax_deg = keep * thr / focal * 180.0 / M_PI;
    const std::vector<double> d = SampsonDistancesPx(matches, camera0, camera1, pose);
    std::vector<bool> next(matches.size());
    for (size_t i = 0; i < matches.size(); ++i) next[i] = d[i] < thr;
    int changed = 0;
    for (size_t i = 0; i < matches.size(); ++i) changed += next[i] != mask[i];
    if (changed <= options.reselect_stable_fraction * n) break;
    mask = next;
  }
  // The last BA ran on exactly the points of `mask` (the loop breaks before changing it after).
  const int n_in = Count(mask);
  if (n_in < options.min_inliers || ba.points.size() != static_cast<size_t>(n_in)) {
    res.status = GeometricStatus::kTooFewInliers;
    res.message = "too few inliers after RANSAC and cheirality (" + std::to_string(n_in) +
                  ", need " + std::to_string(options.min_inliers) + ")";
    res.timings.refine_ms = MsSince(t0);
    return res;
  }
  res.timings.refine_ms = MsSince(t0);
  res.ba_report = ba.report;
  res.theta = theta;
  res.pose = pose;
  res.points = ba.points;
  res.inlier_mask = mask;
  res.num_inliers = n_in;
  res.inlier_sigma_px = std::sqrt(2.0 * ba.report.final_cost / std::max(1, n_in - 5));
  if (!ba.report.converged) {
    res.status = GeometricStatus::kBaNotConverged;
    res.message = "bundle adjustment did not converge (" + ba.report.termination + " after " +
                  std::to_string(ba.report.iterations) + " iterations)";
    return res;
  }

  res.median_parallax_deg = Median(parallax);
  // Transfer error x1 - H x0 carries the noise of both images: sqrt(2) sigma per coordinate.
  const double h_threshold =
      std::max(options.min_reselect_threshold_px,
               options.reselect_sigmas * std::sqrt(2.0) * res.inlier_sigma_px);
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  res.h_ratio = HomographyInlierRatio(matches, mask, h_threshold, &H);
  // A plane (or a pure rotation: every point on the plane at infinity) fits one homography; the
  // homography's other decompositions are refined too, since RANSAC's E may be the wrong twin.
  if (res.h_ratio >= options.planar_h_ratio && options.resolve_planar_ambiguity) {
    t0 = Clock::now();
    const double noise_parallax_deg = keep * options.reselect_sigmas * res.inlier_sigma_px /
                                      (0.5 * (camera0.MeanFocal() + camera1.MeanFocal())) * 180.0 /
                                      M_PI;
    auto alt = BestPlanarAlternative(matches.Select(mask), camera0, camera1, H, ba,
                                     noise_parallax_deg, options.ba);
    if (alt) {
      res.planar_alternative_taken = true;  // (also set when the twin was settled before)
      res.ba_report = alt->report;
      res.theta = alt->theta;
      res.pose = PoseFromTheta(alt->theta);
      res.points = alt->points;
      res.median_parallax_deg = Median(ParallaxDeg(res.pose, res.points));
    }
    res.timings.refine_ms += MsSince(t0);
  }
  if (res.median_parallax_deg < options.low_parallax_deg)
    res.configuration = TwoViewConfiguration::kLowParallax;
  else if (res.h_ratio >= options.planar_h_ratio)
    res.configuration = TwoViewConfiguration::kPlanar;
  else
    res.configuration = TwoViewConfiguration::kGeneral;

  t0 = Clock::now();
  res.uncertainty = ComputePoseUncertainty(matches.Select(mask), camera0, camera1, res.theta,
                                           res.points, options.uncertainty);
  res.timings.uncertainty_ms = MsSince(t0);
  res.status = GeometricStatus::kSuccess;
  return res;
}

}  // namespace uafusion
