// What the network and the fusion found on one pair (train/inference.h computes it). A plain
// struct in the core layers so that io/result_json.h can write it without LibTorch.
#pragma once

#include <array>
#include <string>

#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

struct NetworkEstimate {
  PoseVector theta_d, lambda_d;  // the network alone
  PoseVector theta_f, lambda_f;  // fused with geometry (theta_d when the model does not fuse)
  PoseVector weight_g;           // geometry's share of each fused parameter, in [0, 1]
  PoseVector lambda_g = PoseVector::Zero();  // geometry's inverse variances about the pose the
                                             // fusion used (the mixture's, where it had twins)
  bool calibrated = false;  // the model's sigma calibration scaled lambda_g, lambda_d, lambda_f
  std::string calibration_source;  // when calibrated: the pairs `uafusion calibrate` fitted on
  int calibration_pairs = 0;       // ... and how many
  std::string gate = "none";        // the fusion's consistency gate (fusion/fusion_gate.h)
  double gate_threshold = 0.0;      // the chi-square quantile it compared with
  PoseVector gate_chi2 = PoseVector::Zero();  // innovation chi2 of theta_d against theta_g
  std::array<bool, kNumPoseParams> gate_rejected{};  // the gate rejected the network there
  bool network_rejected() const {  // for at least one parameter
    for (bool r : gate_rejected)
      if (r) return true;
    return false;
  }
  int geometric_minima = 0;   // geometry's likely minima where it had more than one (the
                              // planar twin), else 0
  int geometric_minimum = 0;  // which one the fusion used (0: the solver's own pose)
  double geometric_minimum_share = 1.0;  // its probability given the network (1: not chosen)
  bool geometric_minimum_own_sigma = false;  // fused under that minimum's own sigma, the fused
                                             // sigma widened by the others (minimum_choice.h)
  double ms = 0.0;  // network and fusion time
};

}  // namespace uafusion
