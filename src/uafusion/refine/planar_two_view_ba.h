// Two-view bundle adjustment of a planar scene: theta = (alpha, beta, yaw, pitch, roll), the
// plane m (m . X = 1 in camera 0) and one point on the plane per correspondence (2 degrees of
// freedom each), camera 0 fixed at [I | 0]. See planar_reprojection_cost.h.
//
// Why: on a plane the free-point BA (two_view_ba.h) is not the maximum-likelihood model of the
// data. Its points can leave the plane to absorb noise, and its cost valley is so flat that
// poses degrees from the truth fit better than the truth does. The plane's 2n + 8 parameters
// are the model the data obey; the pose it gives is the homography's, refined in the gold
// standard (reprojection) sense.
#pragma once

#include <optional>
#include <vector>

#include "uafusion/features/correspondences.h"
#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/refine/two_view_ba.h"

namespace uafusion {

struct PlanarBAResult {
  PoseVector theta = PoseVector::Zero();  // optimized (alpha, beta, yaw, pitch, roll), canonical
  Eigen::Vector3d plane = Eigen::Vector3d::Zero();  // m = n / d in camera 0, 1 / unit baselines
  std::vector<Eigen::Vector3d> points;  // the optimized points on the plane, camera 0 frame
  int num_behind = 0;                   // points behind either camera at the optimum
  TwoViewBAReport report;
};

// The plane that best explains the matches under a given pose, by linear least squares on
// x1 ~ (R + t m^T) x0 (normalized coordinates, algebraic error): the start of the planar BA.
// nullopt when the matches do not determine it (fewer than 2, or a translation they cannot see).
std::optional<Eigen::Vector3d> PlaneFromPose(const Correspondences& matches, const Camera& camera0,
                                             const Camera& camera1, const RelativePose& pose);

// Refines pose, plane and points from theta_init and plane_init; each point starts at its
// observed position in image 0.
PlanarBAResult RefinePlanarTwoView(const Correspondences& matches, const Camera& camera0,
                                   const Camera& camera1, const PoseVector& theta_init,
                                   const Eigen::Vector3d& plane_init,
                                   const TwoViewBAOptions& options);

}  // namespace uafusion
