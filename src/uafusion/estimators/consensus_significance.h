// A-contrario significance of an epipolar consensus (Moisan & Stival 2004, "A probabilistic
// criterion to detect rigid point matches between two images"; ORSA, AC-RANSAC in OpenMVG).
// Among n matches, k of them within a distance of some epipolar geometry can be what chance
// gives: with 30 matches, RANSAC's search over C(30, 5) samples finds 8 random ones that fit one
// E within a pixel. The number of false alarms (NFA) is the expected count of such chance
// consensus sets, under a background model of matches uniform in the image:
//   NFA(k) = N_models * (n - 5) * C(n, k) * C(k, 5) * alpha(eps_k)^(k - 5),
// with N_models = 10 (the 5-point solver's most real solutions), eps_k the k-th smallest Sampson
// distance, and alpha(eps) = 2 * sqrt(2) * eps * D / A the chance that a uniform point of image
// 1 lies within sqrt(2) * eps (a Sampson distance, shared by both images, is about a point-line
// distance over sqrt(2)) of a line crossing the region of diagonal D and area A. The region is the
// bounding box of the matches in image 1 (no image size is needed). The consensus is significant
// where min_k NFA(k) < 1.
#pragma once

#include <vector>

#include "uafusion/features/correspondences.h"

namespace uafusion {

struct ConsensusSignificance {
  double log10_nfa = 0.0;     // min over k of log10 NFA(k) (+inf: no k > 5, or a degenerate box)
  int num_inliers = 0;        // the k of that minimum
  double threshold_px = 0.0;  // its Sampson distance eps_k, pixels
};

// sampson_px: each match's Sampson distance to the model, pixels (SampsonDistancesPx).
ConsensusSignificance EpipolarConsensusSignificance(const Correspondences& matches,
                                                    const std::vector<double>& sampson_px);

}  // namespace uafusion
