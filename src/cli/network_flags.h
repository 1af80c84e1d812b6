// The network for the commands that use it (eval --method dnn|fused, pose): where the shipped
// model is, loading with a one-line error, and the JSON fields of a network estimate.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "uafusion/pipeline/image_pair_solver.h"

#ifdef UAFUSION_WITH_TORCH
#include "uafusion/net/model_io.h"
#include "uafusion/train/inference.h"
#endif

namespace uafusion::cli {

// $UAFUSION_MODEL, else models/uafusion_default.pt beside or above the executable's folder.
std::string DefaultModelPath();

#ifdef UAFUSION_WITH_TORCH
// Throws CommandError with the loader's message. An empty path means DefaultModelPath().
PoseNet LoadNetworkOrThrow(const std::string& path);

// theta_g, lambda_g, theta_d, lambda_d, theta_f, lambda_f (five numbers each, alpha beta yaw pitch
// roll), weight_g, R, t and covariance_f (diagonal: the fusion is per parameter) of the fused
// pose, and timings_ms (match, geometric, network) with their sum time_ms.
nlohmann::json NetworkEstimateToJson(const ImagePairResult& solved,
                                     const NetworkEstimate& estimate);
#endif

}  // namespace uafusion::cli
