// From two images (or imported matches) to the geometric pose: image preparation, SIFT matching
// and EstimateGeometricPose, timed per stage.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "uafusion/features/correspondences.h"
#include "uafusion/features/sift_matcher.h"
#include "uafusion/pipeline/geometric_pose.h"

namespace uafusion {

struct ImagePairOptions {
  int max_side = 1024;             // resize so the longer image side is at most this (0: never)
  SiftMatcherOptions sift;         // used when no matches are given
  GeometricPoseOptions geometric;  // RANSAC, BA and uncertainty; its thresholds in the pixels the
                                   // matches were measured in (ImagePairResult::threshold_scale)

  void Check() const;
};

struct ImagePairResult {
  GeometricPoseResult geometric;  // pose, uncertainty and reports
  Correspondences matches;        // in pixels of the prepared images
  Camera camera0, camera1;        // intrinsics of the prepared images
  cv::Mat image0, image1;         // the prepared (rotated, resized) images the matches are in
  int num_keypoints0 = 0, num_keypoints1 = 0;
  // The factor on every pixel threshold the solver used. Imported matches: the resize (prepared
  // pixels per original pixel, both images' geometric mean), their noise being in original
  // pixels. SIFT: 1, its keypoints being localized in the resized images (1 original pixel there
  // cost DTU's 1600-pixel pairs 1.8 points of AUC@5; docs/results.md).
  double threshold_scale = 1.0;
  double match_ms = 0.0;  // image preparation and SIFT (or import)
};

// rot0/rot1: counter-clockwise quarter turns applied to each image first. `imported`, when given,
// holds matches in pixels of the original (unrotated, full-size) images.
ImagePairResult SolveImagePair(const cv::Mat& image0, const cv::Mat& image1, const Camera& camera0,
                               const Camera& camera1, const ImagePairOptions& options,
                               const Correspondences* imported = nullptr, int rot0 = 0,
                               int rot1 = 0);

// Starts mapping the heap's pages for SolveImagePair's SIFT on images of these sizes (as read,
// before the max_side resize; ReadImageSize gives them from the headers, before the decode) on a
// thread of its own, so that a caller with other work before solving hides the first pair's page
// faults behind it (`pose` decodes its images and loads its model meanwhile; docs/results.md has
// what it saves). SolveImagePair does not wait for a mapping still under way: its SIFT runs on the
// span's first pages while the rest are mapped. A request that a mapping already covers returns at
// once. Call it only where SIFT will run (no imported matches); a no-op unless the process keeps
// its freed memory (util/allocator_tuning.h).
void StartPrefaultForImageSizes(const cv::Size& size0, const cv::Size& size1,
                                const ImagePairOptions& options);

}  // namespace uafusion
