// Two-view bundle adjustment (the paper's Eq. 1) over theta = (alpha, beta, yaw, pitch, roll)
// and one 3D point per correspondence, camera 0 fixed at [I | 0].
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "uafusion/features/correspondences.h"
#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/util/enum_strings.h"

namespace uafusion {

enum class RobustLoss { kNone, kHuber, kCauchy, kSoftLOne };
inline constexpr EnumTable<RobustLoss, 4> kRobustLossNames = {{{RobustLoss::kNone, "none"},
                                                               {RobustLoss::kHuber, "huber"},
                                                               {RobustLoss::kCauchy, "cauchy"},
                                                               {RobustLoss::kSoftLOne, "soft_l1"}}};
// Also takes "trivial" (Ceres' name for no loss).
std::optional<RobustLoss> RobustLossFromString(const std::string& name);
std::string ToString(RobustLoss loss);

struct TwoViewBAOptions {
  RobustLoss loss = RobustLoss::kNone;  // robust loss on each point's 4 residuals
  double loss_scale_px = 2.0;           // where the robust loss starts to bend, pixels
  int max_iterations = 200;             // Levenberg-Marquardt iteration cap (low parallax is slow)
  double function_tolerance = 1e-10;    // Ceres relative cost-change stop
  double gradient_tolerance = 1e-12;    // Ceres gradient stop
  double parameter_tolerance = 1e-10;   // Ceres relative step stop
  int num_threads = 1;                  // Ceres threads

  void Check() const;
};

struct TwoViewBAReport {
  bool converged = false;     // Ceres stopped on a tolerance, not on the iteration cap or a failure
  std::string termination;    // Ceres termination type
  std::string message;        // Ceres message
  int iterations = 0;         // Levenberg-Marquardt iterations
  double initial_cost = 0.0;  // 0.5 * sum of squared residuals, pixels^2
  double final_cost = 0.0;    // same, at the optimum
  double initial_rms_px = 0.0;  // RMS reprojection error over all residuals before BA
  double final_rms_px = 0.0;    // after BA
  double time_ms = 0.0;         // Ceres solve time
};

struct TwoViewBAResult {
  PoseVector theta =
      PoseVector::Zero();  // optimized (alpha, beta, yaw, pitch, roll), canonical chart
  std::vector<Eigen::Vector3d> points;  // optimized points in camera 0
  TwoViewBAReport report;
};

// matches, points: one 3D point per correspondence (camera 0 frame), same order.
TwoViewBAResult RefineTwoView(const Correspondences& matches, const Camera& camera0,
                              const Camera& camera1, const PoseVector& theta_init,
                              const std::vector<Eigen::Vector3d>& points_init,
                              const TwoViewBAOptions& options);

// Each correspondence's reprojection residuals (4 per point, pixels) at (theta, points).
std::vector<Eigen::Vector4d> ReprojectionResiduals(const Correspondences& matches,
                                                   const Camera& camera0, const Camera& camera1,
                                                   const PoseVector& theta,
                                                   const std::vector<Eigen::Vector3d>& points);

}  // namespace uafusion
