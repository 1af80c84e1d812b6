#include "uafusion/data/procedural_texture.h"

#include <cmath>

namespace uafusion {

namespace {

double Lattice(int64_t i, int64_t j, uint64_t seed) {
  return HashUnit(MixHash(seed ^ MixHash(uint64_t(i) * 0x632be59bd9b4e019ULL + uint64_t(j))));
}

double ValueNoise(double u, double v, uint64_t seed) {
  const double fu = std::floor(u), fv = std::floor(v);
  const int64_t i = int64_t(fu), j = int64_t(fv);
  double a = u - fu, b = v - fv;
  a = a * a * (3 - 2 * a);
  b = b * b * (3 - 2 * b);
  const double v00 = Lattice(i, j, seed), v10 = Lattice(i + 1, j, seed);
  const double v01 = Lattice(i, j + 1, seed), v11 = Lattice(i + 1, j + 1, seed);
  return (v00 * (1 - a) + v10 * a) * (1 - b) + (v01 * (1 - a) + v11 * a) * b;
}

// Multi-scale noise in [0, 1] with sharpened contrast: blob-like structure at every scale.
double Fbm(double u, double v, uint64_t seed) {
  double sum = 0, amp = 1, norm = 0, f = 1;
  for (int k = 0; k < 7; ++k) {
    sum += amp * ValueNoise(u * f, v * f, MixHash(seed + k));
    norm += amp;
    amp *= 0.7;
    f *= 2.13;
  }
  const double x = sum / norm;
  return 1.0 / (1.0 + std::exp(-12.0 * (x - 0.5)));
}

}  // namespace

Eigen::Vector3d TextureColour(const SurfaceTexture& tex, uint64_t face, double u, double v) {
  const double s = tex.scale;
  double x = 0.5;
  switch (tex.pattern) {
    case TexturePattern::kNoise:
      x = Fbm(u * s, v * s, face);
      break;
    case TexturePattern::kStripes:  // stripes bent by coarse noise, so they are not all parallel
      x = 0.5 +
          0.5 * std::sin(2 * M_PI * (u * s + 1.5 * ValueNoise(u * s * 0.3, v * s * 0.3, face)));
      break;
    case TexturePattern::kGradient:
      x = 0.5 + 0.5 * std::tanh(0.3 * (u - v) * s);
      break;
    case TexturePattern::kFlat:
    case TexturePattern::kImage:  // sampled by SampleImageTexture; flat if it reaches here
      x = 0.5;
      break;
  }
  x = 0.5 + tex.richness * (x - 0.5);
  const Eigen::Vector3d c0(0.15 + 0.3 * HashUnit(MixHash(face + 1)),
                           0.15 + 0.3 * HashUnit(MixHash(face + 2)),
                           0.15 + 0.3 * HashUnit(MixHash(face + 3)));
  const Eigen::Vector3d c1(0.6 + 0.4 * HashUnit(MixHash(face + 4)),
                           0.6 + 0.4 * HashUnit(MixHash(face + 5)),
                           0.6 + 0.4 * HashUnit(MixHash(face + 6)));
  return c0 + x * (c1 - c0);
}

}  // namespace uafusion
