#include "uafusion/fusion/corrected_fusion.h"

namespace uafusion {

PoseVector CorrectedFusedInverseVariance(const PoseVector& lambda_g,
                                         const PoseVector& sigma_scale_g,
                                         const PoseVector& lambda_d,
                                         const PoseVector& sigma_scale_d,
                                         const PoseVector& weight_g, const PoseVector& lambda_f) {
  PoseVector out = lambda_f;
  for (int k = 0; k < kNumPoseParams; ++k) {
    const double sg = sigma_scale_g[k], sd = sigma_scale_d[k];
    if (sg == 1.0 && sd == 1.0) continue;
    const double w = weight_g[k];
    double variance = 0.0;
    if (lambda_g[k] > 0.0) variance += w * w * sg * sg / lambda_g[k];
    if (lambda_d[k] > 0.0) variance += (1.0 - w) * (1.0 - w) * sd * sd / lambda_d[k];
    if (variance > 0.0) out[k] = 1.0 / variance;
  }
  return out;
}

}  // namespace uafusion
