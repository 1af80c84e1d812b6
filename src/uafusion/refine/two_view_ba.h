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

// Which solver minimises the BA cost; both reach the same optimum (tests/refine/two_view_lm_test).
enum class BaSolver {
  kSchurLm,  // the project's Levenberg-Marquardt with the points eliminated (two_view_lm.h)
  kCeres,    // Ceres' DENSE_SCHUR Levenberg-Marquardt with autodiff: the reference
};
inline constexpr EnumTable<BaSolver, 2> kBaSolverNames = {
    {{BaSolver::kSchurLm, "schur_lm"}, {BaSolver::kCeres, "ceres"}}};
std::optional<BaSolver> BaSolverFromString(const std::string& name);
std::string ToString(BaSolver solver);

struct TwoViewBAOptions {
  BaSolver solver = BaSolver::kSchurLm;  // schur_lm: several times faster than Ceres, same optimum
  RobustLoss loss = RobustLoss::kNone;  // robust loss on each point's 4 residuals
  double loss_scale_px = 2.0;           // where the robust loss starts to bend, pixels
  int max_iterations = 200;             // Levenberg-Marquardt iteration cap (low parallax is slow)
  double function_tolerance = 1e-10;    // relative cost-change stop (Ceres' meaning, both solvers)
  double gradient_tolerance = 1e-12;    // gradient max-norm stop (ditto)
  double parameter_tolerance = 1e-10;   // relative step stop (ditto)
  int num_threads = 1;                  // Ceres threads (schur_lm runs on one)

  void Check() const;
};

struct TwoViewBAReport {
  std::string solver;         // which solver ran: ToString(BaSolver)
  bool converged = false;     // stopped on a tolerance, not on the iteration cap or a failure
  std::string termination;    // Ceres' termination type names, whichever solver ran
  std::string message;        // the solver's message
  int iterations = 0;         // Levenberg-Marquardt iterations
  double initial_cost = 0.0;  // 0.5 * sum of squared residuals, pixels^2
  double final_cost = 0.0;    // same, at the optimum
  double initial_rms_px = 0.0;  // RMS reprojection error over all residuals before BA
  double final_rms_px = 0.0;    // after BA
  double time_ms = 0.0;         // solve time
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
