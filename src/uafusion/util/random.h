// Seeded random draws on std::mt19937_64 (the one engine of the project, so a seed means the
// same stream everywhere).
#pragma once

#include <Eigen/Core>
#include <random>
#include <type_traits>

namespace uafusion {

inline double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// The order of draws. C++ leaves unspecified the order in which a call's arguments are evaluated
// (an overloaded operator's operands among them), so an expression holding two draws, such as
// Vector2d(g(rng), g(rng)), drew different numbers under GCC (which goes last to first) and clang
// (first to last): one seed was not one scene. Every draw here and in data/ now has a statement of
// its own, and where one value takes several draws they come in the order GCC gave them, so that
// every scene, test and documented number made before (all with GCC) stays exactly as it was.
// scripts/seeded_draws.sh checks both. (The distributions are the standard library's: libstdc++,
// which clang uses too on Debian; libc++'s draw other numbers from the same engine.)

// A vector of N draws, its last coordinate drawn first (the order above):
// DrawLastFirst<2>([&] { return g(rng); }) is what Vector2d(g(rng), g(rng)) was under GCC.
template <int N, class Draw>
auto DrawLastFirst(Draw&& draw) {
  Eigen::Matrix<std::decay_t<decltype(draw())>, N, 1> v;
  for (int i = N - 1; i >= 0; --i) v[i] = draw();
  return v;
}

// A direction uniform on the unit sphere (a normalized isotropic Gaussian).
inline Eigen::Vector3d RandomUnitVector(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return DrawLastFirst<3>([&] { return g(rng); }).normalized();
}

}  // namespace uafusion
