// The network for the commands that use it (eval --method dnn|fused, pose): where the shipped
// model is, and loading it with a one-line error. Its estimate's JSON is io/result_json.h's.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#ifdef UAFUSION_WITH_TORCH
#include "uafusion/net/model_io.h"
#include "uafusion/train/inference.h"
#endif

namespace uafusion::cli {

// --gate, --gate-probability, --geometric-minimum and --minimum-sigma: override the model's fusion
// options (fusion/fusion_gate_options.h).
struct GateFlags {
  std::string mode;          // none, pair or parameter; empty: the model's
  double probability = 0.0;  // in (0, 1); 0: the model's
  std::string minimum;  // choose or reported (geometry's minimum to fuse with); empty: the model's
  std::string minimum_sigma;  // own or mixture (geometry's sigma there); empty: the model's
};
void AddGateFlags(CLI::App* sub, GateFlags* flags);
// --geometric-minimum and --minimum-sigma (fusion/minimum_choice.h), for pose and eval. calibrate
// fits with the solver's own minimum: its samples keep one theta_g for the geometric and the fused
// branch.
void AddMinimumFlag(CLI::App* sub, GateFlags* flags);

// $UAFUSION_MODEL, else models/uafusion_default.pt beside or above the executable's folder.
std::string DefaultModelPath();

#ifdef UAFUSION_WITH_TORCH
// Throws CommandError with the loader's message. An empty path means DefaultModelPath().
// The gate flags, when given, replace the model's gate.
PoseNet LoadNetworkOrThrow(const std::string& path, const GateFlags& gate = {});
#endif

}  // namespace uafusion::cli
