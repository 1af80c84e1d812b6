// JSON for the geometric solution, the fields of `eval`'s JSONL and `geometric --json`.
// Fixed names (other tools read them): theta_g = (alpha, beta, yaw, pitch, roll) in radians,
// lambda_g = their five inverse variances (1/rad^2), inliers, time_ms (total, with the split in
// timings_ms); eval adds img0, img1,
// method, err_R, err_t (degrees).
#pragma once

#include <nlohmann/json.hpp>

#include "uafusion/eval/pose_metrics.h"
#include "uafusion/pipeline/geometric_pose.h"

namespace uafusion {

// Every field of a geometric result. A non-finite number is written as null.
nlohmann::json GeometricResultToJson(const GeometricPoseResult& result);

nlohmann::json ErrorSummaryToJson(const ErrorSummary& summary);

// A finite double, or null.
nlohmann::json JsonNumber(double v);
// The five numbers of theta (or of its inverse variances), in the order alpha beta yaw pitch roll.
nlohmann::json PoseVectorToJson(const PoseVector& v);

}  // namespace uafusion
