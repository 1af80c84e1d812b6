// The uncertainty of a pose whose cost has more than one minimum: the planar twin (a plane's
// homography has two physical decompositions that fit exactly alike) and the other
// decompositions. A single Gaussian about the best minimum says nothing of the others, and an
// estimate that picked the wrong one then has a NEES in the thousands.
//
// Each minimum j has the likelihood exp(-(cost_j - cost_best) / sigma^2) relative to the best
// (cost = half the sum of squared residuals, sigma^2 the variance of one residual), and its own
// first-order covariance Sigma_j. The covariance about the reported (best) pose of that mixture
// is its second moment:
//
//   Sigma = sum_j w_j (Sigma_j + d_j d_j^T),   d_j = theta_j - theta_best,  w = normalized,
//
// which is Sigma_best where the others are far worse, and spans the twin where it fits as well.
#pragma once

#include <vector>

#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/uncertainty/pose_uncertainty.h"

namespace uafusion {

struct PoseMinimum {
  PoseVector theta = PoseVector::Zero();
  PoseMatrix covariance = PoseMatrix::Zero();  // its own first-order covariance, rad^2
  double cost = 0.0;                           // 0.5 * sum of squared residuals, px^2
};

// The weights w_j of `minima` against the best (cost best_cost, weight before normalizing 1).
std::vector<double> MinimumWeights(double best_cost, const std::vector<PoseMinimum>& minima,
                                   double sigma2);

// `best` (valid, at theta_best with cost best_cost) widened by the other minima, as above:
// covariance, information (its inverse) and inverse variances replaced; the flags kept.
// Returns `best` unchanged when there are no others or their weight is negligible.
PoseUncertainty WidenByOtherMinima(const PoseUncertainty& best, const PoseVector& theta_best,
                                   double best_cost, const std::vector<PoseMinimum>& minima,
                                   double sigma2);

}  // namespace uafusion
