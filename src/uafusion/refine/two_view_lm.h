// The two-view BA of two_view_ba.h (the paper's Eq. 1: theta and one 3D point per match) solved
// by the project's own Levenberg-Marquardt, the default (BaSolver::kSchurLm). Each point's 3x3
// block is eliminated in closed form, leaving a 5x5 system in the pose, as Ceres' DENSE_SCHUR
// does; the Jacobian is the analytic one of geometry/reprojection_jacobian.h; the trust region
// follows Ceres' rules (radius, step quality, Jacobi scaling, the three tolerances, the iteration
// cap), so it stops where Ceres stops and reaches the same optimum (tests/refine). Written by hand
// for speed: on a problem of 5 + 3n unknowns Ceres' general machinery (autodiff, preprocessing,
// block-sparse storage) costs several times the arithmetic (bench/speed_bench's
// BM_BundleAdjustment rows against BM_BundleAdjustmentCeres). Internal to refine/, like
// ba_solve.h: call RefineTwoView, which checks the options and that there is a point per match.
#pragma once

#include <vector>

#include "uafusion/refine/two_view_ba.h"

namespace uafusion {

// The same contract as RefineTwoView with options.solver == BaSolver::kCeres, on inputs it has
// checked; the report's termination uses Ceres' names (CONVERGENCE, NO_CONVERGENCE, FAILURE).
TwoViewBAResult SolveTwoViewLm(const Correspondences& matches, const Camera& camera0,
                               const Camera& camera1, const PoseVector& theta_init,
                               const std::vector<Eigen::Vector3d>& points_init,
                               const TwoViewBAOptions& options);

}  // namespace uafusion
