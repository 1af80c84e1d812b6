// Seeded random draws on std::mt19937_64 (the one engine of the project, so a seed means the
// same stream everywhere).
#pragma once

#include <Eigen/Core>
#include <random>

namespace uafusion {

inline double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// A direction uniform on the unit sphere (a normalized isotropic Gaussian).
inline Eigen::Vector3d RandomUnitVector(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

}  // namespace uafusion
