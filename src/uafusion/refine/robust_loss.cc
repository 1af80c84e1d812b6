#include "uafusion/refine/robust_loss.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace uafusion {

RobustLossTerms EvaluateRobustLoss(RobustLoss loss, double scale, double s) {
  // Ceres floors rho' at the smallest double so that a far outlier keeps a weight above zero.
  constexpr double kMinWeight = std::numeric_limits<double>::min();
  const double b = scale * scale;
  switch (loss) {
    case RobustLoss::kNone:
      return {s, 1.0};
    case RobustLoss::kHuber: {
      if (s <= b) return {s, 1.0};
      const double r = std::sqrt(s);
      return {2.0 * scale * r - b, std::max(kMinWeight, scale / r)};
    }
    case RobustLoss::kCauchy: {
      const double sum = 1.0 + s / b;
      return {b * std::log(sum), std::max(kMinWeight, 1.0 / sum)};
    }
    case RobustLoss::kSoftLOne: {
      const double root = std::sqrt(1.0 + s / b);
      return {2.0 * b * (root - 1.0), std::max(kMinWeight, 1.0 / root)};
    }
  }
  return {s, 1.0};
}

}  // namespace uafusion
