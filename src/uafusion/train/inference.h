// The network and the fusion on one pair at inference: what `eval --method dnn|fused` and
// `pose` report.
#pragma once

#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/net/pose_net.h"
#include "uafusion/pipeline/network_estimate.h"
#include "uafusion/pipeline/network_input.h"

namespace uafusion {

// input: from MakeNetworkInput (or a training-cache row, which holds one); its geometric part is
// used for the fusion.
// Where geometry has more than one likely minimum (NetworkInput::minima) and the model's
// gate.choose_minimum is on, the fusion runs against the one the network makes likeliest
// (fusion/minimum_choice.h); e.geometric_minimum says which.
NetworkEstimate EstimateWithNetwork(PoseNet& net, const NetworkInput& input);

// The network alone on one pair, without fusion or calibration: theta_d and its raw lambda_d (the
// median mode's constants in that mode). What `uafusion calibrate` fits the scales on.
struct RawNetworkPose {
  PoseVector theta_d = PoseVector::Zero();
  PoseVector lambda_d = PoseVector::Zero();  // 1/rad^2
};
RawNetworkPose RunNetworkAlone(PoseNet& net, const NetworkInput& input);

}  // namespace uafusion
