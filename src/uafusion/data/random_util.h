// Seeded random draws shared by the synthetic-data generators.
#pragma once

#include <Eigen/Core>
#include <random>

namespace uafusion {

// A direction uniform on the unit sphere.
inline Eigen::Vector3d RandomUnitVector(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

}  // namespace uafusion
