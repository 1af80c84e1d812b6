// Seeded synthetic two-view problems with exact ground truth: random 3D points seen by two
// cameras, projected with pixel noise, plus uniform outliers. For tests and benchmarks.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "uafusion/features/correspondences.h"
#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

enum class SyntheticMotion { kGeneral, kForward, kSideways, kRotationOnly };

struct SyntheticTwoViewOptions {
  int num_points = 500;          // correspondences, inliers plus outliers
  double outlier_ratio = 0.25;   // fraction replaced by uniform random matches
  double noise_px = 1.0;         // Gaussian pixel noise per coordinate, both images
  int width = 640;               // image width, pixels
  int height = 480;              // image height, pixels
  double focal_px = 500.0;       // focal length of both cameras, pixels
  double min_depth = 4.0;        // scene depth range in camera 0, units of the baseline
  double max_depth = 12.0;       // ...
  double planar_fraction = 0.0;  // share of the points on one plane (1: a planar scene)
  double max_rotation_deg = 15;  // relative rotation angle is drawn in [0, this]
  SyntheticMotion motion = SyntheticMotion::kGeneral;  // direction of the baseline
  uint64_t seed = 0;                                   // every draw comes from this

  void Check() const;
};

struct SyntheticTwoView {
  Camera camera0, camera1;
  RelativePose cam1_from_cam0;          // ground truth, unit t
  Eigen::Vector3d t_metric;             // ground-truth t at the scale the points use
  Correspondences matches;              // noisy pixels, inliers and outliers shuffled
  std::vector<bool> is_inlier;          // ground-truth inlier mask
  std::vector<Eigen::Vector3d> points;  // true 3D point of each inlier (camera 0), else zero
};

SyntheticTwoView MakeSyntheticTwoView(const SyntheticTwoViewOptions& options);

// Re-draws only the pixel noise of the inliers of a problem (outliers kept), for Monte Carlo.
Correspondences RedrawNoise(const SyntheticTwoView& problem, double noise_px, uint64_t seed);

}  // namespace uafusion
