// User image textures (`uafusion synth --textures DIR`): read once, kept as linear RGB floats,
// sampled bilinearly and wrapped (tiled) over the surface coordinates.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "uafusion/data/scene_renderer.h"

namespace uafusion {

// Every .png/.jpg/.jpeg/.bmp/.tif/.tiff/.webp in dir (not recursive), sorted by name so that a
// seed picks the same texture on any machine, each shrunk to at most max_side pixels. nullopt with
// *error when dir is missing, holds no readable image, or an image there does not decode.
std::optional<std::shared_ptr<const std::vector<cv::Mat>>> LoadImageTextures(const std::string& dir,
                                                                             int max_side,
                                                                             std::string* error);

// Linear RGB albedo of `image` (CV_32FC3) at surface coordinates (u, v): texture.scale tiles per
// world unit, contrast scaled by texture.richness.
Eigen::Vector3d SampleImageTexture(const cv::Mat& image, const SurfaceTexture& texture, double u,
                                   double v);

}  // namespace uafusion
