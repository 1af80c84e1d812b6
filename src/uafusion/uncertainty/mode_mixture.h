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
  double selection_cost = 0.0;  // px^2: what the minima were ranked by, which may weigh more data
                                // than cost (the plane model: the points off the plane too)
};

// One minimum with its share of the mixture (the shares of a mixture sum to 1).
struct WeightedMinimum {
  PoseVector theta = PoseVector::Zero();
  PoseMatrix covariance = PoseMatrix::Zero();  // its own first-order covariance, rad^2
  double weight = 0.0;                         // its likelihood's share, in (0, 1]
  // Its share under the selection costs, in [0, 1]: the evidence that ranked it, for a choice
  // among them (fusion/minimum_choice.h).
  double selection_weight = 0.0;
};

// The weights w_j of `minima` against the best (cost best_cost, weight before normalizing 1),
// under the cost `cost` names (PoseMinimum::cost, or selection_cost against the best's).
std::vector<double> MinimumWeights(double best_cost, const std::vector<PoseMinimum>& minima,
                                   double sigma2, double PoseMinimum::*cost = &PoseMinimum::cost);

// The mixture of `best` (theta_best, its own covariance, costs best_cost and
// best_selection_cost) and `minima`, the best first, with normalized weights and selection
// weights. Only the best (both weights 1) where the others' weight is negligible.
std::vector<WeightedMinimum> MixtureOfMinima(const PoseVector& theta_best,
                                             const PoseMatrix& covariance_best, double best_cost,
                                             double best_selection_cost,
                                             const std::vector<PoseMinimum>& minima, double sigma2);

// The second moment of `mixture` about its k-th minimum: sum_j w_j (Sigma_j + d_j d_j^T), d_j =
// theta_j - theta_k (ThetaDifference).
PoseMatrix MixtureCovarianceAbout(const std::vector<WeightedMinimum>& mixture, size_t k);

// `best` (valid, at theta_best with cost best_cost) widened by the other minima, as above:
// covariance, information (its inverse) and inverse variances replaced; the flags kept.
// Returns `best` unchanged when there are no others or their weight is negligible.
PoseUncertainty WidenByOtherMinima(const PoseUncertainty& best, const PoseVector& theta_best,
                                   double best_cost, const std::vector<PoseMinimum>& minima,
                                   double sigma2);

// `best` (valid, the mixture's first minimum) widened to the mixture's second moment about it;
// `best` unchanged where the mixture has one minimum. WidenByOtherMinima is this on
// MixtureOfMinima.
PoseUncertainty WidenByMixture(const PoseUncertainty& best,
                               const std::vector<WeightedMinimum>& mixture);

}  // namespace uafusion
