#include "uafusion/refine/planar_two_view_ba.h"

#include <Eigen/Cholesky>

#include "uafusion/geometry/skew.h"
#include "uafusion/refine/ba_solve.h"
#include "uafusion/refine/planar_reprojection_cost.h"

namespace uafusion {

namespace {

Eigen::Vector3d Ray(const Eigen::Vector2d& u) { return Eigen::Vector3d(u.x(), u.y(), 1.0); }

}  // namespace

std::optional<Eigen::Vector3d> PlaneFromPose(const Correspondences& matches, const Camera& camera0,
                                             const Camera& camera1, const RelativePose& pose) {
  if (matches.size() < 2) return std::nullopt;
  // b x (R a + t (a . m)) = 0  <=>  ([b]x t a^T) m = -[b]x R a, three rows (rank 2) per match.
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < matches.size(); ++i) {
    const Eigen::Vector3d a = Ray(camera0.Normalize(matches.x0[i]));
    const Eigen::Matrix3d B = Skew(Ray(camera1.Normalize(matches.x1[i])));
    const Eigen::Matrix3d A = (B * pose.t) * a.transpose();
    AtA += A.transpose() * A;
    Atb -= A.transpose() * (B * pose.R * a);
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(AtA);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-12 * AtA.trace()))
    return std::nullopt;
  const Eigen::Vector3d m = ldlt.solve(Atb);
  if (!m.allFinite()) return std::nullopt;
  return m;
}

PlanarBAResult RefinePlanarTwoView(const Correspondences& matches, const Camera& camera0,
                                   const Camera& camera1, const PoseVector& theta_init,
                                   const Eigen::Vector3d& plane_init,
                                   const TwoViewBAOptions& options) {
  options.Check();
  PlanarBAResult result;
  double rot[3] = {theta_init[kYaw], theta_init[kPitch], theta_init[kRoll]};
  double tr[2] = {theta_init[kAlpha], theta_init[kBeta]};
  Eigen::Vector3d m = plane_init;
  std::vector<Eigen::Vector2d> u(matches.size());
  ceres::Problem problem;
  for (size_t i = 0; i < matches.size(); ++i) {
    u[i] = camera0.Normalize(matches.x0[i]);
    problem.AddResidualBlock(
        PlanarReprojectionCost::Create(camera0, camera1, matches.x0[i], matches.x1[i]),
        MakeLoss(options.loss, options.loss_scale_px), rot, tr, m.data(), u[i].data());
  }
  result.theta = SolveTwoViewProblem(options, rot, tr, &problem, &result.report);
  result.plane = m;
  const RelativePose pose = PoseFromTheta(result.theta);
  result.points.reserve(u.size());
  for (const Eigen::Vector2d& ui : u) {
    const double inverse_depth = m.dot(Ray(ui));
    const Eigen::Vector3d X = Ray(ui) / inverse_depth;
    result.num_behind += !(inverse_depth > 0.0 && (pose.R * X + pose.t).z() > 0.0);
    result.points.push_back(X);
  }
  const double n = std::max<size_t>(1, matches.size());
  result.report.initial_rms_px = std::sqrt(2.0 * result.report.initial_cost / (4.0 * n));
  result.report.final_rms_px = std::sqrt(2.0 * result.report.final_cost / (4.0 * n));
  if (!result.plane.allFinite()) result.report.converged = false;
  return result;
}

}  // namespace uafusion
