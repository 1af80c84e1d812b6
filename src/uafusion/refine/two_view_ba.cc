#include "uafusion/refine/two_view_ba.h"

#include <ceres/ceres.h>

#include <chrono>
#include <stdexcept>

#include "uafusion/refine/ba_solve.h"
#include "uafusion/refine/reprojection_cost.h"
#include "uafusion/refine/two_view_lm.h"

namespace uafusion {

std::optional<RobustLoss> RobustLossFromString(const std::string& name) {
  if (name == "trivial") return RobustLoss::kNone;
  return EnumFromString(kRobustLossNames, name);
}

std::string ToString(RobustLoss loss) { return EnumToString(kRobustLossNames, loss); }

std::optional<BaSolver> BaSolverFromString(const std::string& name) {
  return EnumFromString(kBaSolverNames, name);
}

std::string ToString(BaSolver solver) { return EnumToString(kBaSolverNames, solver); }

void TwoViewBAOptions::Check() const {
  if (!(loss_scale_px > 0.0)) throw std::invalid_argument("TwoViewBAOptions: loss_scale_px <= 0");
  if (max_iterations < 1) throw std::invalid_argument("TwoViewBAOptions: max_iterations < 1");
  if (!(function_tolerance > 0.0 && gradient_tolerance > 0.0 && parameter_tolerance > 0.0))
    throw std::invalid_argument("TwoViewBAOptions: tolerances must be > 0");
  if (num_threads < 1) throw std::invalid_argument("TwoViewBAOptions: num_threads < 1");
}

double ResidualRms(const std::vector<Eigen::Vector4d>& r) {
  double s = 0.0;
  for (const auto& v : r) s += v.squaredNorm();
  return r.empty() ? 0.0 : std::sqrt(s / (4.0 * r.size()));
}

ceres::LossFunction* MakeLoss(RobustLoss loss, double scale) {
  switch (loss) {
    case RobustLoss::kNone:
      return nullptr;
    case RobustLoss::kHuber:
      return new ceres::HuberLoss(scale);
    case RobustLoss::kCauchy:
      return new ceres::CauchyLoss(scale);
    case RobustLoss::kSoftLOne:
      return new ceres::SoftLOneLoss(scale);
  }
  return nullptr;
}

namespace {

ceres::Solver::Options MakeSolverOptions(const TwoViewBAOptions& options) {
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_SCHUR;  // points eliminated first: small reduced system
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.gradient_tolerance = options.gradient_tolerance;
  solver.parameter_tolerance = options.parameter_tolerance;
  solver.num_threads = options.num_threads;
  solver.logging_type = ceres::SILENT;
  return solver;
}

void FillReport(const ceres::Solver::Summary& summary, const PoseVector& theta, double time_ms,
                TwoViewBAReport* rep) {
  rep->solver = ToString(BaSolver::kCeres);
  rep->time_ms = time_ms;
  rep->termination = ceres::TerminationTypeToString(summary.termination_type);
  rep->message = summary.message;
  rep->iterations = static_cast<int>(summary.iterations.size()) - 1;
  rep->initial_cost = summary.initial_cost;
  rep->final_cost = summary.final_cost;
  rep->converged = summary.termination_type == ceres::CONVERGENCE &&
                   std::isfinite(summary.final_cost) && theta.allFinite();
}

}  // namespace

PoseVector CanonicalTheta(const double rot[3], const double tr[2]) {
  const TranslationAngles ta = CanonicalTranslationAngles(tr[0], tr[1]);
  PoseVector theta;
  theta << ta.alpha, ta.beta, WrapAngle(rot[0]), rot[1], WrapAngle(rot[2]);
  // Pitch past +-pi/2 is the same rotation in another chart: re-extract to stay canonical.
  if (std::abs(rot[1]) > M_PI_2) {
    const EulerAngles e = EulerFromRotation(RotationFromEuler<double>(rot[0], rot[1], rot[2]));
    theta.tail<3>() << e.yaw, e.pitch, e.roll;
  }
  return theta;
}

PoseVector SolveTwoViewProblem(const TwoViewBAOptions& options, const double rot[3],
                               const double tr[2], ceres::Problem* problem,
                               TwoViewBAReport* report) {
  ceres::Solver::Summary summary;
  const auto t0 = std::chrono::steady_clock::now();
  ceres::Solve(MakeSolverOptions(options), problem, &summary);
  const double time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const PoseVector theta = CanonicalTheta(rot, tr);
  FillReport(summary, theta, time_ms, report);
  return theta;
}

std::vector<Eigen::Vector4d> ReprojectionResiduals(const Correspondences& matches,
                                                   const Camera& camera0, const Camera& camera1,
                                                   const PoseVector& theta,
                                                   const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector4d> out(matches.size());
  const double rot[3] = {theta[kYaw], theta[kPitch], theta[kRoll]};
  const double tr[2] = {theta[kAlpha], theta[kBeta]};
  for (size_t i = 0; i < matches.size(); ++i) {
    TwoViewReprojectionCost cost(camera0, camera1, matches.x0[i], matches.x1[i]);
    cost(rot, tr, points[i].data(), out[i].data());
  }
  return out;
}

namespace {

TwoViewBAResult SolveWithCeres(const Correspondences& matches, const Camera& camera0,
                               const Camera& camera1, const PoseVector& theta_init,
                               const std::vector<Eigen::Vector3d>& points_init,
                               const TwoViewBAOptions& options) {
  TwoViewBAResult result;
  double rot[3] = {theta_init[kYaw], theta_init[kPitch], theta_init[kRoll]};
  double tr[2] = {theta_init[kAlpha], theta_init[kBeta]};
  result.points = points_init;
  ceres::Problem problem;
  for (size_t i = 0; i < matches.size(); ++i) {
    problem.AddResidualBlock(
        TwoViewReprojectionCost::Create(camera0, camera1, matches.x0[i], matches.x1[i]),
        MakeLoss(options.loss, options.loss_scale_px), rot, tr, result.points[i].data());
  }
  result.theta = SolveTwoViewProblem(options, rot, tr, &problem, &result.report);
  return result;
}

}  // namespace

TwoViewBAResult RefineTwoView(const Correspondences& matches, const Camera& camera0,
                              const Camera& camera1, const PoseVector& theta_init,
                              const std::vector<Eigen::Vector3d>& points_init,
                              const TwoViewBAOptions& options) {
  options.Check();
  if (points_init.size() != matches.size())
    throw std::invalid_argument("RefineTwoView: one point per correspondence is required");
  TwoViewBAResult result =
      options.solver == BaSolver::kSchurLm
          ? SolveTwoViewLm(matches, camera0, camera1, theta_init, points_init, options)
          : SolveWithCeres(matches, camera0, camera1, theta_init, points_init, options);
  result.report.initial_rms_px =
      ResidualRms(ReprojectionResiduals(matches, camera0, camera1, theta_init, points_init));
  result.report.final_rms_px =
      ResidualRms(ReprojectionResiduals(matches, camera0, camera1, result.theta, result.points));
  return result;
}

}  // namespace uafusion
