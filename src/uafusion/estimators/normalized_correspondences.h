// Matches in each camera's normalized coordinates, the form every solver and cheirality test of
// this layer takes: computed once per pair, and kept beside the factors that turn an error there
// into pixels.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "uafusion/estimators/sampson_error.h"
#include "uafusion/features/correspondences.h"
#include "uafusion/geometry/camera.h"

namespace uafusion {

struct NormalizedCorrespondences {
  std::vector<Eigen::Vector3d> x0, x1;  // K^-1 (u, v, 1) of each camera, in the matches' order
  std::vector<double> score;            // the matcher's confidence (may be empty), as given
  SampsonScale scale;                   // normalized Sampson error to pixels

  size_t size() const { return x0.size(); }
  static NormalizedCorrespondences Of(const Correspondences& matches, const Camera& camera0,
                                      const Camera& camera1);
};

}  // namespace uafusion
