// Procedural surface textures: multi-scale value noise, stripes, gradients and flat colours, as
// pure functions of a seed and the surface coordinates (so rendering needs no texture memory and
// antialiasing is plain supersampling).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "uafusion/data/scene_renderer.h"

namespace uafusion {

uint64_t MixHash(uint64_t x);  // splitmix64 finalizer
double HashUnit(uint64_t h);   // in [0, 1)

// Linear RGB albedo in [0, 1] of `texture` at surface coordinates (u, v); face_seed varies the
// colours per face.
Eigen::Vector3d TextureColour(const SurfaceTexture& texture, uint64_t face_seed, double u,
                              double v);

}  // namespace uafusion
