// 5-point RANSAC for the essential matrix followed by recoverPose's cheirality test: OpenCV's
// findEssentialMat (Nister's solver; RANSAC, LMedS, USAC, MAGSAC++) or the project's own
// LO-RANSAC (estimators/lo_ransac.h). Pixels are normalized with each camera's own K first, so the
// two images may have different intrinsics; the threshold stays in pixels.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "uafusion/estimators/lo_ransac.h"
#include "uafusion/features/correspondences.h"
#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/util/enum_strings.h"

namespace uafusion {

enum class RansacMethod {
  kRansac,
  kLmeds,
  kUsacDefault,
  kUsacMagsac,
  kUsacAccurate,
  kLoRansac,  // ours: estimators/lo_ransac.h
};
inline constexpr EnumTable<RansacMethod, 6> kRansacMethodNames = {
    {{RansacMethod::kRansac, "ransac"},
     {RansacMethod::kLmeds, "lmeds"},
     {RansacMethod::kUsacDefault, "usac"},
     {RansacMethod::kUsacMagsac, "magsac"},
     {RansacMethod::kUsacAccurate, "usac-accurate"},
     {RansacMethod::kLoRansac, "lo-ransac"}}};
std::optional<RansacMethod> RansacMethodFromString(const std::string& name);
std::string ToString(RansacMethod method);

struct EssentialRansacOptions {
  RansacMethod method = RansacMethod::kLoRansac;  // ours since 2026-12-24 (docs/results.md: 3x
                                                  // faster than MAGSAC++, higher AUCs, a few
                                                  // medians a little worse)
  double threshold_px = 1.0;   // inlier threshold, pixels (converted with the mean focal length);
                               // the pipeline re-selects from the residuals afterwards. 3 px is
                               // 5x faster but picks the wrong planar twin more often
  double confidence = 0.9999;  // RANSAC confidence
  int max_iterations = 10000;  // RANSAC iteration cap of OpenCV's methods
  int min_iterations = 100;    // lo-ransac: samples drawn at least (OpenCV's have no such floor)
  int lo_max_iterations = LoRansacOptions{}.max_iterations;  // lo-ransac's cap (its samples
                                                             // cost a tenth of OpenCV's)
  uint64_t seed = 0;           // lo-ransac's draws (OpenCV's methods use cv::theRNG)

  void Check() const;
};

// OpenCV's own defaults for findEssentialMat (RANSAC, 1 px, confidence 0.999, 1000 iterations):
// the plain baseline that evaluations and benchmarks compare against.
EssentialRansacOptions OpenCvDefaultRansacOptions();

// The RANSAC stage's configuration and what it did.
struct EssentialRansacReport {
  RansacMethod method = RansacMethod::kLoRansac;    // which estimator ran
  double threshold_px = 0.0;                        // its inlier threshold, pixels
  double confidence = 0.0;                          // its stopping confidence
  // lo-ransac's own (samples, models, local optimizations, MSAC cost, PROSAC, ms); OpenCV's
  // methods report none of these.
  std::optional<LoRansacReport> lo_ransac;

  static EssentialRansacReport Configured(const EssentialRansacOptions& options);  // nothing run
};

struct EssentialRansacResult {
  bool success = false;           // false: no model was found or every hypothesis was rejected
  std::string message;            // why it failed, for the user
  RelativePose pose;              // cam1_from_cam0 with unit t
  std::vector<bool> inlier_mask;  // RANSAC inliers that also pass recoverPose's cheirality test
  int num_ransac_inliers = 0;     // inliers of findEssentialMat
  int num_inliers = 0;            // of those, in front of both cameras
  EssentialRansacReport report;
};

EssentialRansacResult EstimateEssentialRansac(const Correspondences& matches, const Camera& camera0,
                                              const Camera& camera1,
                                              const EssentialRansacOptions& options);

// The fundamental matrix of cam1_from_cam0 in pixels: x1^T F x0 = 0 for a match (x0, x1).
Eigen::Matrix3d FundamentalFromPose(const Camera& camera0, const Camera& camera1,
                                    const RelativePose& cam1_from_cam0);

// First-order geometric (Sampson) distance of each match to the epipolar geometry of
// cam1_from_cam0, in pixels (the distance in the joint 4D space of both images).
std::vector<double> SampsonDistancesPx(const Correspondences& matches, const Camera& camera0,
                                       const Camera& camera1, const RelativePose& pose);

}  // namespace uafusion
