// BA-Net's ScanNet test split (2000 pairs, DeepV2D's data/scannet/scannet_test.txt) over a
// ScanNet SensReader export. The list has four lines a pair, the two colour frames then their
// depth frames, as .../<scene>/rgb/frame-XXXXXX.color.jpg; only the scene and frame ids are used.
// The export holds, per scene, color/<id>.jpg, pose/<id>.txt (4x4 camera-to-world) and
// intrinsic/intrinsic_depth.txt. As DeepV2D does, images are resized to 640x480 and K is the depth
// intrinsics; T_0to1 = inv(c2w_1) c2w_0.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "uafusion/io/pairs_file.h"

namespace uafusion {

struct ScannetBanetOptions {
  std::string root;  // the SensReader export: ROOT/<scene>/{color,pose,intrinsic}/
  int width = 640;   // images are resized to width x height (K is for this size)
  int height = 480;
};

// nullopt with *error naming the list line, or the export file, on bad input.
std::optional<std::vector<PairRecord>> ReadScannetBanet(const std::string& list,
                                                        const ScannetBanetOptions& options,
                                                        std::string* error);

}  // namespace uafusion
