#include "uafusion/fusion/corrected_fusion.h"

namespace uafusion {

PoseVector CorrectedFusedInverseVariance(const PoseVector& lambda_g, const PoseVector& sigma_scale,
                                         const PoseVector& lambda_d, const PoseVector& weight_g,
                                         const PoseVector& lambda_f) {
  PoseVector out = lambda_f;
  for (int k = 0; k < kNumPoseParams; ++k) {
    if (sigma_scale[k] == 1.0) continue;
    const double w = weight_g[k];
    double variance = 0.0;
    if (lambda_g[k] > 0.0) variance += w * w * sigma_scale[k] * sigma_scale[k] / lambda_g[k];
    if (lambda_d[k] > 0.0) variance += (1.0 - w) * (1.0 - w) / lambda_d[k];
    if (variance > 0.0) out[k] = 1.0 / variance;
  }
  return out;
}

}  // namespace uafusion
