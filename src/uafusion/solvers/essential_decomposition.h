// The four factorizations E = [t]x R of an essential matrix, and the one that puts given
// correspondences in front of both cameras (the cheirality test on a minimal sample, as PoseLib
// applies it to every hypothesis: an E whose sample cannot lie in front of both cameras is not a
// possible motion, whatever its epipolar fit).
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

// (R, t) for R in {U W V^T, U W^T V^T} and t = +-u3 (unit), with det(U) = det(V) = 1.
std::array<RelativePose, 4> DecomposeEssential(const Eigen::Matrix3d& E);

// The factorization under which every correspondence (normalized coordinates, x1^T E x0 = 0)
// triangulates at positive depth in both cameras; nullopt where none does.
std::optional<RelativePose> PoseWithPointsInFront(const Eigen::Matrix3d& E,
                                                  const std::vector<Eigen::Vector3d>& x0,
                                                  const std::vector<Eigen::Vector3d>& x1);

// recoverPose's test without OpenCV: the factorization under which the most of the masked
// correspondences lie in front of both cameras and closer than max_depth (in units of the unit
// baseline: farther ones carry no sign, as recoverPose's distanceThresh); *in_front marks them.
RelativePose MostPointsInFront(const Eigen::Matrix3d& E, const std::vector<Eigen::Vector3d>& x0,
                               const std::vector<Eigen::Vector3d>& x1,
                               const std::vector<bool>& mask, double max_depth,
                               std::vector<bool>* in_front);

}  // namespace uafusion
