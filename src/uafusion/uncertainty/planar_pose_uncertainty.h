// Geometric uncertainty of the planar BA optimum (refine/planar_two_view_ba.h).
//
// The parameters are the pose (5), the plane m (3, m . X = 1 in camera 0) and each point's
// normalized coordinate u_i in camera 0 (2). With the free-point Jacobian of reprojection_
// jacobian.h, X_i = (u_i, 1) / (m . (u_i, 1)) gives d r / d u_i = B_i dX/du and d r / d m =
// B_i dX/dm. Each point is eliminated on its own (its 4x2 block's left null space, from a
// Householder QR) into an 8x8 information over (pose, plane), and the plane is then eliminated
// too: S = S_pp - S_pm S_mm^-1 S_mp. With the residual variance, sigma^2 = RSS / (2n - 8).
#pragma once

#include <vector>

#include "uafusion/features/correspondences.h"
#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/uncertainty/pose_uncertainty.h"

namespace uafusion {

// theta, plane and points (on the plane, camera 0) at the planar BA optimum, one point per
// correspondence. options.elimination is not used (always the QR).
PoseUncertainty ComputePlanarPoseUncertainty(const Correspondences& matches, const Camera& camera0,
                                             const Camera& camera1, const PoseVector& theta,
                                             const Eigen::Vector3d& plane,
                                             const std::vector<Eigen::Vector3d>& points,
                                             const PoseUncertaintyOptions& options);

}  // namespace uafusion
