// Which geometric sigma a sigma calibration (`uafusion calibrate`) was fitted on, and whether a
// run gives the same. Its geometric and fused scales are ratios to the sigma_g of that run: the
// RANSAC decides the inlier sets and errors, and the sigma correction the sigma itself, so another
// RANSAC or another correction file leaves the scales fitted for something else.
#pragma once

#include <string>

#include "uafusion/eval/sigma_calibration.h"
#include "uafusion/pipeline/geometric_pose.h"

namespace uafusion {

// The correction as a calibration records it: "sha256:" and its file's checksum, "none" (the
// first-order sigma) or "none, unscaled" (the paper's plain J^T J); empty for a correction made
// in code, which has no checksum to compare.
std::string SigmaCorrectionIdentity(const GeometricPoseOptions& geometric);

// Records in *calibration the RANSAC and sigma correction of `geometric`.
void RecordCalibrationGeometry(const GeometricPoseOptions& geometric,
                               SigmaCalibration* calibration);

// Empty when `calibration` was fitted on the geometric sigma that `geometric` gives, or does not
// say what it was fitted on; else one line naming what differs and how to refit.
std::string CalibrationGeometryMismatch(const SigmaCalibration& calibration,
                                        const GeometricPoseOptions& geometric);

}  // namespace uafusion
