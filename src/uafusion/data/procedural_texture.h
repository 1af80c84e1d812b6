// Procedural surface textures: multi-scale value noise, stripes, gradients and flat colours, as
// pure functions of a seed and the surface coordinates (so rendering needs no texture memory and
// antialiasing is plain supersampling).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "uafusion/data/scene_renderer.h"
#include "uafusion/util/hash.h"

namespace uafusion {

// Linear RGB albedo in [0, 1] of `texture` at surface coordinates (u, v); face_seed varies the
// colours per face.
Eigen::Vector3d TextureColour(const SurfaceTexture& texture, uint64_t face_seed, double u,
                              double v);

}  // namespace uafusion
