// The homography side of the two-view configuration: how much of a match set one homography
// explains (COLMAP's H inlier ratio, which flags a planar scene or a pure rotation), and the
// physical decompositions of that homography (a plane has two poses that fit equally up to noise,
// the "planar twin").
#pragma once

#include <Eigen/Core>
#include <vector>

#include "uafusion/features/correspondences.h"
#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

// Which of the masked matches the pixel homography H_px (image 0 to image 1) transfers within
// threshold_px: ||H x0 - x1|| < threshold_px. Unmasked matches are false.
std::vector<bool> HomographyInlierMask(const Correspondences& matches,
                                       const std::vector<bool>& mask, const Eigen::Matrix3d& H_px,
                                       double threshold_px);

// The share of the masked matches that one homography (OpenCV's USAC, its USAC_FAST preset: at
// most max_iterations samples, confidence 0.99) fits within threshold_px of transfer error, with
// that homography in pixels in *H_px. 0 (and *H_px untouched) with fewer than 4 masked matches or
// no fit. USAC's sampler restarts from one seed on every call, so the ratio is a function of the
// matches, and a lower cap changes nothing where the adaptive stopping rule ends the search
// first. USAC rather than OpenCV's plain RANSAC: on a general scene no homography explains most
// matches, so the search runs to its cap, and USAC's samples cost a fifth (bench/speed_bench).
double HomographyInlierRatio(const Correspondences& matches, const std::vector<bool>& mask,
                             double threshold_px, Eigen::Matrix3d* H_px, int max_iterations = 500);

// The decompositions of a pixel homography from image 0 to image 1 into cam1_from_cam0 poses with
// unit t (cv::decomposeHomographyMat on K1^-1 H K0), in OpenCV's order; those whose translation
// vanishes (a pure rotation has no direction) are left out.
std::vector<RelativePose> HomographyDecompositions(const Eigen::Matrix3d& H_px,
                                                   const Camera& camera0, const Camera& camera1);

}  // namespace uafusion
