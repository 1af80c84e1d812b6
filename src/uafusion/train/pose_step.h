// One forward pass of a batch with the configured uncertainty mode (net/net_config.h): the
// network's pose, the fusion with geometry, the pose reported at inference, and the training
// loss. Training and evaluation both go through here, so they cannot drift apart.
#pragma once

#include "uafusion/fusion/fusion_gate.h"
#include "uafusion/net/pose_net.h"
#include "uafusion/train/cache_batch.h"

namespace uafusion {

struct PoseStep {
  PoseNetOutput net;           // theta_d, log lambda_d (constant in the median mode)
  FusedPose fused;             // theta_f, log lambda_f (= the network's in the "none" mode)
  torch::Tensor gate_chi2;     // [B, 5] innovation chi2 of the fusion (fusion_gate.h), if fused
  torch::Tensor gate_rejected; // [B, 5] bool: the gate rejected the network (inference only)
  torch::Tensor theta_output;  // what the model reports: theta_f, or theta_d without fusion
  torch::Tensor loss;          // scalar; undefined for a batch without theta_gt (inference)
};

// In eval mode (net->is_training() false) the fusion goes through the config's gate; training
// keeps the paper's plain fusion, whose gradient reaches every pair.
PoseStep RunPoseStep(PoseNet& net, const PoseBatch& batch, double rotation_weight = 1.0,
                     bool want_attention = false);

// The fusion of s's network pose with the geometry of `batch`, a batch of the same pairs with
// another theta_g and lambda_g: RunPoseStep's fusion without running the network again, for a
// network that does not read theta_g (NetConfig::reads_geometry() false). No loss.
void FuseStepWith(PoseNet& net, const PoseBatch& batch, PoseStep* s);

}  // namespace uafusion
