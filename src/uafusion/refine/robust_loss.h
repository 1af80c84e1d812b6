// The robust losses of TwoViewBAOptions, as Ceres defines them (ceres/loss_function.h), for the
// project's own Levenberg-Marquardt (two_view_lm.h): rho(s) of a squared residual norm s and its
// derivative, so that both solvers minimise the same cost, 0.5 * sum of rho(|r_i|^2).
#pragma once

#include "uafusion/refine/two_view_ba.h"

namespace uafusion {

struct RobustLossTerms {
  double rho = 0.0;   // rho(s), pixels^2
  double rho1 = 1.0;  // rho'(s) > 0: the weight of the point's residuals in the normal equations
};

// scale: where the loss starts to bend, pixels (TwoViewBAOptions::loss_scale_px); s >= 0.
RobustLossTerms EvaluateRobustLoss(RobustLoss loss, double scale, double s);

}  // namespace uafusion
