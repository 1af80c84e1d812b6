// Geometry-guided choice of geometry's minimum (beyond the paper). Where the solver's cost has
// more than one likely minimum (the planar twin: a plane's two homography decompositions fit the
// plane alike, and only the points off it, if any, tell them apart), geometry's likelihood is the
// mixture sum_k w_k N(theta; theta_k, Sigma_k) (uncertainty/mode_mixture.h), and the network is a
// second, independent measurement of the pose. The minimum it makes likeliest is the one with the
// largest
//   s_k N(theta_d; theta_k, Sigma_k + Sigma_d),   Sigma_d = diag(1 / lambda_d),
// (the angles compared the short way round), where s_k is the minimum's selection weight: the
// evidence that ranked the minima, the points off the plane included, so that the network has to
// outweigh what already told the twins apart. The fusion then runs against that minimum, with
// geometry's own sigma about it: the mixture's second moment about theta_k under geometry's
// weights w, the same widening the reported pose gets. So a network that cannot tell the twins
// apart (large Sigma_d) leaves geometry's choice, and geometry's sigma never narrows on the
// network's word: the network moves the pose only through the fusion that follows.
#pragma once

#include <vector>

#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/uncertainty/mode_mixture.h"

namespace uafusion {

struct MinimumChoice {
  size_t index = 0;               // the chosen minimum (0: geometry's own choice)
  std::vector<double> posterior;  // each minimum's share given the network, sums to 1
};

// minima: geometry's (at least one, weights summing to 1, the reported one first); theta_d and
// lambda_d (> 0) the network's pose and inverse variances. Throws std::invalid_argument on an
// empty mixture or a lambda_d that is not positive.
MinimumChoice ChooseGeometricMinimum(const std::vector<WeightedMinimum>& minima,
                                     const PoseVector& theta_d, const PoseVector& lambda_d);

// Geometry's inverse variances about its k-th minimum, what the fusion weighs it by: 1 / diag of
// the mixture's second moment about it (MixtureCovarianceAbout).
PoseVector InverseVariancesAbout(const std::vector<WeightedMinimum>& minima, size_t k);

// With FusionGateOptions::own_minimum_sigma the fusion runs against the k-th minimum under its own
// first-order sigma, so a network the gate lets through cannot pull the pose to a point between
// the twins that fits neither. Its fused inverse variances lambda_f (> 0) at theta_f are then
// widened back by the others, under geometry's weights w (the network's word narrows nothing):
//   var_p = w_k (1 / lambda_f,p + d_k,p^2) + sum_{j != k} w_j (Sigma_j,pp + d_j,p^2),
//   d_j = theta_j - theta_f (ThetaDifference),
// the mixture's second moment about theta_f with the k-th minimum's own covariance replaced by the
// fused one. Returns 1 / var; a lambda_f of 0 (no information) stays 0.
PoseVector WidenFusedByMixture(const std::vector<WeightedMinimum>& minima, size_t k,
                               const PoseVector& theta_f, const PoseVector& lambda_f);

}  // namespace uafusion
