// Two-view triangulation for cam1_from_cam0 (see pose_parameterization.h), on normalized image
// coordinates. Camera 0 is [I | 0].
#pragma once

#include <Eigen/Core>
#include <optional>

#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

struct TriangulatedPoint {
  Eigen::Vector3d X;          // in camera 0's frame
  double parallax_deg = 0.0;  // angle between the two viewing rays at X
  bool in_front = true;       // depth > min_depth in both cameras
};

// Angle between the viewing rays of X (camera 0 frame) from both camera centres, degrees.
double ParallaxDeg(const RelativePose& cam1_from_cam0, const Eigen::Vector3d& X);

// Linear (DLT) triangulation. nullopt when the point is not in front of both cameras
// (depth <= min_depth in either, in units of |t|) or the rays are parallel.
std::optional<TriangulatedPoint> TriangulatePoint(const RelativePose& cam1_from_cam0,
                                                  const Eigen::Vector2d& n0,
                                                  const Eigen::Vector2d& n1,
                                                  double min_depth = 1e-6);

// The same, but a point behind a camera is returned with in_front = false, and a point at
// infinity is placed far along camera 0's ray. With parallax below the noise, the sign of the
// depth is not determined by the data, so a caller may keep such points.
std::optional<TriangulatedPoint> TriangulatePointAnyDepth(const RelativePose& cam1_from_cam0,
                                                          const Eigen::Vector2d& n0,
                                                          const Eigen::Vector2d& n1,
                                                          double min_depth = 1e-6);

// The DLT's homogeneous point: the unit v minimizing |A v| (A's smallest right singular vector,
// up to sign). By inverse iteration on a Givens QR of A (cheapest for the DLT's A, whose first
// two rows, camera 0's [-1 0 x 0; 0 -1 y 0], are triangular already), with a 4x4 SVD where it
// does not converge in a few steps (near the epipole); *by_svd (may be null) says which. NaN
// where A is not finite.
Eigen::Vector4d DltNullVector(const Eigen::Matrix4d& A, bool* by_svd = nullptr);

}  // namespace uafusion
