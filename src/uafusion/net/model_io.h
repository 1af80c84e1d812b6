// Model files: the network's parameters and buffers with its NetConfig as JSON (and, once
// `uafusion calibrate` has run, its sigma calibration as JSON), in one LibTorch archive, so that a
// model loads with no other file. Writes go to a temporary name, then rename.
#pragma once

#include <optional>
#include <string>

#include "uafusion/net/pose_net.h"

namespace uafusion {

// false with *error on a write failure.
bool SaveModel(PoseNet& net, const std::string& path, std::string* error);

// nullopt with *error on a missing file, a file that is not a uafusion model, a model of another
// config version, or parameters that do not fit the config.
std::optional<PoseNet> LoadModel(const std::string& path, std::string* error);

}  // namespace uafusion
