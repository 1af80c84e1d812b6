// The two images of a pair record, wherever they live: image files, or views inside a DeMoN h5
// container; resized when the record says so (the K in the record is for the resized image).
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/io/pairs_file.h"

namespace uafusion {

// view is 0 or 1. nullopt with *error when the image is missing or does not decode.
std::optional<cv::Mat> ReadPairImage(const PairRecord& record, int view, std::string* error);

// The record's ground truth for the images as matched (after rot0/rot1), R made exactly
// orthonormal (text files round it), t unit.
RelativePose GroundTruthPose(const PairRecord& record);

}  // namespace uafusion
