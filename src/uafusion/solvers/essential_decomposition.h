// The four factorizations E = [t]x R of an essential matrix, and the one that puts given
// correspondences in front of both cameras (the cheirality test on a minimal sample, as PoseLib
// applies it to every hypothesis: an E whose sample cannot lie in front of both cameras is not a
// possible motion, whatever its epipolar fit).
#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <optional>
#include <vector>

#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

// (R, t) for R in {U W V^T, U W^T V^T} and t = +-u3 (unit), with det(U) = det(V) = 1.
std::array<RelativePose, 4> DecomposeEssential(const Eigen::Matrix3d& E);

// The same four factorizations without an SVD (a fifth of its time), for an E that is essential
// to rounding, as a minimal solver's are (Horn 1990): scaled to |E|_F^2 = 2, so that |t| = 1,
// cof(E) = t t^T R, whose largest column gives t, and R = cof(E) - [t]x E; the other rotation is
// cof(E) + [t]x E = (2 t t^T - I) R, the twist. On an E with unequal singular values (a noisy
// one) R would not be orthogonal: DecomposeEssential there.
std::array<RelativePose, 4> DecomposeExactEssential(const Eigen::Matrix3d& E);

// Whether the correspondence (normalized coordinates) triangulates at a depth in (0, max_depth)
// in both cameras under the pose (depths by least squares on d1 x1 = d0 R x0 + t).
bool InFrontOfBoth(const RelativePose& cam1_from_cam0, const Eigen::Vector3d& x0,
                   const Eigen::Vector3d& x1,
                   double max_depth = std::numeric_limits<double>::infinity());

// The factorization under which every correspondence (normalized coordinates, x1^T E x0 = 0)
// triangulates at positive depth in both cameras; nullopt where none does. E: essential to
// rounding (a minimal solver's; DecomposeExactEssential). Points: a std::vector or std::array of
// Eigen::Vector3d (a minimal sample is the solver's array, so no copy).
template <typename Points>
std::optional<RelativePose> PoseWithPointsInFront(const Eigen::Matrix3d& E, const Points& x0,
                                                  const Points& x1) {
  for (const RelativePose& p : DecomposeExactEssential(E)) {
    bool all = true;
    for (size_t i = 0; i < x0.size() && all; ++i) all = InFrontOfBoth(p, x0[i], x1[i]);
    if (all) return p;
  }
  return std::nullopt;
}

// recoverPose's test without OpenCV: the factorization under which the most of the masked
// correspondences lie in front of both cameras and closer than max_depth (in units of the unit
// baseline: farther ones carry no sign, as recoverPose's distanceThresh); *in_front marks them.
RelativePose MostPointsInFront(const Eigen::Matrix3d& E, const std::vector<Eigen::Vector3d>& x0,
                               const std::vector<Eigen::Vector3d>& x1,
                               const std::vector<bool>& mask, double max_depth,
                               std::vector<bool>* in_front);

}  // namespace uafusion
