// From a pose information matrix to a PoseUncertainty: the scaling by the residual variance, the
// conditioning and the inverse on the observable directions. Shared by the free-point
// (pose_uncertainty.h) and the planar (planar_pose_uncertainty.h) uncertainty.
#pragma once

#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/uncertainty/pose_uncertainty.h"

namespace uafusion {

// S: the 5x5 pose information for unit pixel noise; rss: the sum of squared residuals (px^2);
// point_min, point_max: the extreme eigenvalues of the eliminated point blocks (for the
// condition estimate). out->dof must be set (> 0). Fills the rest of *out; out->valid says
// whether it worked.
void FinishPoseUncertainty(PoseMatrix S, double rss, double point_min, double point_max,
                           const PoseUncertaintyOptions& options, PoseUncertainty* out);

}  // namespace uafusion
