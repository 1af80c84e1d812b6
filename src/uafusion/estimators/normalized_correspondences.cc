#include "uafusion/estimators/normalized_correspondences.h"

#include <Eigen/Geometry>

namespace uafusion {

NormalizedCorrespondences NormalizedCorrespondences::Of(const Correspondences& matches,
                                                        const Camera& camera0,
                                                        const Camera& camera1) {
  NormalizedCorrespondences n;
  n.x0.reserve(matches.size());
  n.x1.reserve(matches.size());
  for (size_t i = 0; i < matches.size(); ++i) {
    n.x0.push_back(camera0.Normalize(matches.x0[i]).homogeneous());
    n.x1.push_back(camera1.Normalize(matches.x1[i]).homogeneous());
  }
  n.score = matches.score;
  n.scale = SampsonScale::Of(camera0, camera1);
  return n;
}

}  // namespace uafusion
