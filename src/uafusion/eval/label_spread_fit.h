// A scale of sigma fitted beside a spread of the labels. Ground truth from a depth camera, a
// reconstruction or a tracker has errors of its own (7-Scenes': about 1 deg of rotation and
// several degrees of translation direction). Scaling sigma until it covers the errors against such
// labels makes it cover the labels' error too, and so too wide on data whose labels are exact.
// Here the errors against the labels are modelled as e ~ N(0, (scale sigma)^2 + label_sigma^2),
// with label_sigma constant over the set, and both are fitted; only the scale belongs to the
// estimator.
//
// What tells them apart: a constant spread makes the pairs with the smallest sigma look the most
// over-confident. So the median z^2 is matched to a Gaussian's on the half of the samples with the
// smaller sigma and on the half with the larger sigma at once. Medians, as in FitSigmaScale, so
// gross failures do not decide it. A constant floor of the estimator's own error (an uncorrected
// lens, say) looks the same: attributing it to the labels is the user's statement about them.
#pragma once

#include <vector>

namespace uafusion {

struct SigmaScaleAndLabelSpread {
  double scale = 1.0;        // of sigma
  double label_sigma = 0.0;  // the labels' spread, in the errors' unit (0: none seen)
};

// The median of e^2 / ((scale sigma)^2 + label_sigma^2).
double MedianZSquared(const std::vector<double>& errors, const std::vector<double>& sigmas,
                      double scale, double label_sigma);

// The scale at which that median is a Gaussian's (kMedianChiSquare1), for a given label spread;
// with label_sigma = 0 it is FitSigmaScale of e / sigma. Where the spread alone covers more than
// the errors ask, the smallest scale searched (1e-6). errors and sigmas of equal length, sigma >
// 0; NaN without samples.
double FitSigmaScaleBesideLabelSpread(const std::vector<double>& errors,
                                      const std::vector<double>& sigmas, double label_sigma);

// Both at once (see above). label_sigma = 0 where the half with the smaller sigma is not the worse
// covered one: no constant floor is seen. Throws on lengths that differ.
SigmaScaleAndLabelSpread FitSigmaScaleAndLabelSpread(const std::vector<double>& errors,
                                                     const std::vector<double>& sigmas);

}  // namespace uafusion
