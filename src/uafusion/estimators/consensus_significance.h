// A-contrario significance of an epipolar consensus (Moisan & Stival 2004, "A probabilistic
// criterion to detect rigid point matches between two images"; ORSA, AC-RANSAC in OpenMVG).
// Among n matches, k of them near some epipolar geometry can be what chance gives: with 30
// matches, RANSAC's search among the C(30, 5) samples finds 8 random ones that fit one E within a
// pixel. The number of false alarms (NFA) is the expected count of such chance consensus sets,
// under the background model of ORSA: x0 fixed, x1 uniform in the region of image 1's matches:
//   NFA(k) = N_models * (n - 5) * C(n, k) * C(k, 5) * alpha(eps_k)^(k - 5),
// with N_models = 10 (the 5-point solver's most real solutions), eps_k the k-th smallest distance
// of x1 to its epipolar line in image 1, and alpha(eps) = 2 eps D / A the chance that a uniform
// point lies within eps of a line across the matches' bounding box in image 1 (diagonal D, area
// A; no image size is needed). The consensus is significant where min_k NFA(k) < 1. The pose
// tested is the refined one, not a sample's model, so eps_k is a little smaller than a sample's
// would be: the test leans to accepting.
#pragma once

#include "uafusion/features/correspondences.h"
#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

struct ConsensusSignificance {
  double log10_nfa = 0.0;     // min over k of log10 NFA(k); +inf: n <= 5 or a degenerate region
  int num_inliers = 0;        // the k of that minimum
  double threshold_px = 0.0;  // its distance eps_k, pixels of image 1
};

// The significance of the consensus of cam1_from_cam0 over every match.
ConsensusSignificance EpipolarConsensusSignificance(const Correspondences& matches,
                                                    const Camera& camera0, const Camera& camera1,
                                                    const RelativePose& cam1_from_cam0);

}  // namespace uafusion
