// What the two-view BAs (two_view_ba.h, planar_two_view_ba.h) share: the loss, the solver's
// settings, the canonical chart of the result and the report. Internal to refine/.
#pragma once

#include <ceres/ceres.h>

#include "uafusion/refine/two_view_ba.h"

namespace uafusion {

// RMS over every residual of the points (4 each), pixels.
double ResidualRms(const std::vector<Eigen::Vector4d>& residuals);

// nullptr for RobustLoss::kNone (Ceres' convention); the problem takes ownership.
ceres::LossFunction* MakeLoss(RobustLoss loss, double scale);

// (alpha, beta, yaw, pitch, roll) of a solver's raw rotation (yaw, pitch, roll) and translation
// (alpha, beta) in the canonical chart of pose_parameterization.h.
PoseVector CanonicalTheta(const double rotation[3], const double translation[2]);

// Solves a two-view problem whose pose blocks are rotation (yaw, pitch, roll) and translation
// (alpha, beta): Levenberg-Marquardt with the points eliminated first (DENSE_SCHUR), silent.
// Returns theta in the canonical chart and fills everything of *report but the RMS errors.
PoseVector SolveTwoViewProblem(const TwoViewBAOptions& options, const double rotation[3],
                               const double translation[2], ceres::Problem* problem,
                               TwoViewBAReport* report);

}  // namespace uafusion
