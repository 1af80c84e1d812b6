// Relative-pose error statistics as reported by the paper (mean angular errors) and by SuperGlue
// (pose AUC at 5/10/20 degrees of max(err_R, err_t)).
#pragma once

#include <vector>

#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/util/statistics.h"

namespace uafusion {

struct PoseErrors {
  double rot_deg = 180.0;    // angle of R_est R_gt^T
  double trans_deg = 180.0;  // angle between the translation directions, min(e, 180 - e)
};

// trans_deg folds the sign as SuperGlue's evaluation does: min(e, 180 - e). If the ground-truth
// translation is ~zero the direction is undefined and trans_deg is NaN.
PoseErrors ComputePoseErrors(const RelativePose& estimate, const RelativePose& ground_truth);

struct ErrorSummary {
  int pairs = 0;                  // pairs evaluated, failures included
  int failures = 0;               // pairs where the method gave no pose (error 180)
  double rot_err_mean = 0.0;      // degrees
  double rot_err_median = 0.0;    // degrees
  double trans_err_mean = 0.0;    // degrees, NaN ground-truth directions left out
  double trans_err_median = 0.0;  // degrees
  double auc5 = 0.0;              // percent
  double auc10 = 0.0;             // percent
  double auc20 = 0.0;             // percent
};

// Area under the recall curve of `errors` up to each threshold, normalized (SuperGlue's
// pose_auc), in percent. Errors may include 180 (failures).
std::vector<double> PoseAuc(std::vector<double> errors, const std::vector<double>& thresholds);

ErrorSummary SummarizeErrors(const std::vector<PoseErrors>& errors, int failures);

}  // namespace uafusion
