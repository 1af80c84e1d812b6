// The network for the commands that use it (eval --method dnn|fused, pose): where the shipped
// model is, and loading it with a one-line error. Its estimate's JSON is io/result_json.h's.
#pragma once

#include <string>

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
#endif

}  // namespace uafusion::cli
