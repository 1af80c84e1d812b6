// Command-line flags for the geometric pipeline, shared by the subcommands.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "uafusion/pipeline/image_pair_solver.h"

namespace uafusion::cli {

struct PipelineFlags {
  std::string ransac = "magsac";
  std::string loss = "none";
  bool no_reselect = false;
  bool unscaled = false;
};

// fx,fy,cx,cy; throws CommandError naming the flag.
Camera ParseCameraFlag(const std::string& text, const std::string& flag);

void AddPipelineFlags(CLI::App* app, ImagePairOptions* options, PipelineFlags* flags);
// Turns the string flags into enums; throws CLI::ValidationError on an unknown name.
void ResolvePipelineFlags(const PipelineFlags& flags, ImagePairOptions* options);

}  // namespace uafusion::cli
