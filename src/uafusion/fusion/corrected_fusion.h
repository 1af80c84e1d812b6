// The fused inverse variance once geometry's sigma is corrected (pipeline/sigma_correction.h)
// after a fusion that weighted the first-order one. The network was trained to fuse with the
// first-order lambda_g, so the fusion keeps those weights and the pose; what changes is the
// reported sigma. theta_f = w theta_g + (1 - w) theta_d with independent errors has variance
// w^2 s^2 / lambda_g + (1 - w)^2 / lambda_d; with s = 1 and Bayes' weights that is 1 / (lambda_g +
// lambda_d), the plain fusion's, and where the gate kept geometry (w = 1) it is geometry's.
#pragma once

#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

// The same holds for a calibration of the network's sigma (`uafusion calibrate`, scale c on
// sigma_d, weights kept): (1 - w)^2 c^2 / lambda_d. Where geometry failed (w = 0) that is the
// network's calibrated variance.
//
// lambda_g, lambda_d: as the fusion weighted them; sigma_scale_g, sigma_scale_d: the factors on
// sigma_g and sigma_d; weight_g: geometry's share of each fused parameter. Parameters with both
// factors 1 keep lambda_f as given.
PoseVector CorrectedFusedInverseVariance(const PoseVector& lambda_g,
                                         const PoseVector& sigma_scale_g,
                                         const PoseVector& lambda_d,
                                         const PoseVector& sigma_scale_d,
                                         const PoseVector& weight_g, const PoseVector& lambda_f);

}  // namespace uafusion
