// The network and the fusion on one pair at inference: what `eval --method dnn|fused` and
// `pose` report.
#pragma once

#include "uafusion/data/training_cache.h"
#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/net/pose_net.h"

namespace uafusion {

struct NetworkEstimate {
  PoseVector theta_d, lambda_d;  // the network alone
  PoseVector theta_f, lambda_f;  // fused with geometry (theta_d when the model does not fuse)
  PoseVector weight_g;           // geometry's share of each fused parameter, in [0, 1]
  double ms = 0.0;               // network and fusion time
};

// pair: a cache row (CachedPairFromSolution); its geometric part is used for the fusion.
NetworkEstimate EstimateWithNetwork(PoseNet& net, const CachedPair& pair);

}  // namespace uafusion
