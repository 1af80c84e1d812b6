// Model selection between the free-point two-view model (the essential matrix: 3 degrees of
// freedom a point, 5 for the pose) and the plane model (a homography: 2 a point, 5 + 3), by
// Torr's Geometric Robust Information Criterion (GRIC; Torr, "An assessment of information
// criteria for motion model selection", CVPR 1997):
//
//   GRIC = sum_i min(e_i^2 / sigma^2, lambda3 (r - d)) + lambda1 d n + lambda2 k,
//
// with r = 4 coordinates a match, d the model's dimension, k its parameters, lambda1 = log r,
// lambda2 = log(r n), lambda3 = 2. On a plane both models fit, and the plane model, with one
// parameter a point fewer, wins; a point off the plane costs the plane model up to 4, so a
// share of well-measured points off the plane makes the free-point model win again.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "uafusion/features/correspondences.h"
#include "uafusion/geometry/camera.h"
#include "uafusion/pipeline/geometric_pose.h"
#include "uafusion/uncertainty/mode_mixture.h"

namespace uafusion {

// residuals: 4 per match (pixels); sigma2: the variance of one residual (pixels^2);
// dimension d and parameters k of the model.
double Gric(const std::vector<Eigen::Vector4d>& residuals, double sigma2, int dimension,
            int parameters);

// What the caller needs for the plane model's uncertainty: the other minima (the planar twin)
// with their costs, and the chosen one's cost on the same footing.
struct PlanarSelection {
  std::vector<PoseMinimum> other_minima;
  double best_cost = 0.0;  // px^2: the chosen minimum's plane BA cost (the others' likewise)
  double best_selection_cost = 0.0;  // px^2: ... plus the points off the plane (what chose it)
};

// For a successful result in the planar configuration, or at low parallax with one homography
// (and options.planar_model): fits the plane model on the final inliers that H_px transfers
// within h_threshold_px, from the result's pose and from each decomposition of H_px. Each
// minimum is scored on every final inlier: the plane BA's cost, plus, for the inliers off the
// plane, half their squared Sampson distance (capped at 2 sigma^2) under its pose; these are
// what tells the planar twin apart where the plane cannot. At low parallax it goes on only
// where a likely minimum has the parallax of a non-low-parallax configuration (a plane whose
// free-point fit collapsed, not a near-pure rotation). Where GRIC over all the final inliers
// prefers the best minimum, takes its pose, points, plane, inliers and BA report
// (planar_model_taken) and returns the selection. Sets gric_general and gric_planar when it
// compares. The uncertainty is left to the caller.
std::optional<PlanarSelection> SelectPlanarModel(const Correspondences& matches,
                                                 const Camera& camera0, const Camera& camera1,
                                                 const Eigen::Matrix3d& H_px, double h_threshold_px,
                                                 const GeometricPoseOptions& options,
                                                 GeometricPoseResult* result);

}  // namespace uafusion
