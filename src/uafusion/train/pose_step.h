// One forward pass of a batch with the configured uncertainty mode (net/net_config.h): the
// network's pose, the fusion with geometry, the pose reported at inference, and the training
// loss. Training and evaluation both go through here, so they cannot drift apart.
#pragma once

#include "uafusion/fusion/bayes_fusion.h"
#include "uafusion/net/pose_net.h"
#include "uafusion/train/cache_batch.h"

namespace uafusion {

struct PoseStep {
  PoseNetOutput net;           // theta_d, log lambda_d (constant in the median mode)
  FusedPose fused;             // theta_f, log lambda_f (= the network's in the "none" mode)
  torch::Tensor theta_output;  // what the model reports: theta_f, or theta_d without fusion
  torch::Tensor loss;          // scalar; undefined for a batch without theta_gt (inference)
};

PoseStep RunPoseStep(PoseNet& net, const PoseBatch& batch, double rotation_weight = 1.0,
                     bool want_attention = false);

}  // namespace uafusion
