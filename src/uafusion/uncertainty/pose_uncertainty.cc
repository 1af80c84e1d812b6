#include "uafusion/uncertainty/pose_uncertainty.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <stdexcept>

#include "uafusion/geometry/reprojection_jacobian.h"
#include "uafusion/uncertainty/information_inverse.h"

namespace uafusion {

std::optional<PointElimination> PointEliminationFromString(const std::string& name) {
  if (name == "qr") return PointElimination::kQR;
  if (name == "normal") return PointElimination::kNormalEquations;
  return std::nullopt;
}

void PoseUncertaintyOptions::Check() const {
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0))
    throw std::invalid_argument("PoseUncertaintyOptions: rank_tolerance must be in (0, 1)");
  if (!(ill_conditioned > 1.0 && points_ill_conditioned > 1.0))
    throw std::invalid_argument("PoseUncertaintyOptions: condition thresholds must be > 1");
}

namespace {

// Row vector a = n^T A where n spans the left null space of B (4x3): the part of the point's
// residual that its own 3D point cannot absorb, as a function of the pose.
Eigen::Matrix<double, 1, 5> EliminateByQR(const PointJacobian& J) {
  const Eigen::HouseholderQR<Eigen::Matrix<double, 4, 3>> qr(J.d_point);
  const Eigen::Vector4d n = qr.householderQ() * Eigen::Vector4d::UnitW();
  return n.transpose() * J.d_pose;
}

PoseMatrix EliminateByNormalEquations(const PointJacobian& J) {
  const Eigen::Matrix3d BtB = J.d_point.transpose() * J.d_point;
  const Eigen::Matrix<double, 3, 5> BtA = J.d_point.transpose() * J.d_pose;
  return J.d_pose.transpose() * J.d_pose - BtA.transpose() * BtB.ldlt().solve(BtA);
}

// The pose block's Schur complement, summed point by point, with what the conditioning needs.
struct SchurSum {
  PoseMatrix S = PoseMatrix::Zero();
  double rss = 0.0;  // sum of squared residuals, px^2
  double point_max = 0.0, point_min = std::numeric_limits<double>::infinity();  // point blocks'
                                                                                // eigenvalue range
};

SchurSum SumPointSchurComplements(const Correspondences& matches, const Camera& camera0,
                                  const Camera& camera1, const PoseVector& theta,
                                  const std::vector<Eigen::Vector3d>& points,
                                  const PoseUncertaintyOptions& options) {
  SchurSum sum;
  const ReprojectionJacobianEvaluator jacobian(camera0, camera1, theta);
  for (size_t i = 0; i < matches.size(); ++i) {
    const PointJacobian J = jacobian(points[i], matches.x0[i], matches.x1[i]);
    sum.rss += J.residual.squaredNorm();
    // The point block's extreme eigenvalues within a factor 3, without an eigen-solver:
    // l_max <= trace, and det / e2 (e2 = sum of the 2x2 principal minors) is in [l_min / 3, l_min].
    const Eigen::Matrix3d M = J.d_point.transpose() * J.d_point;
    const double tr = M.trace();
    const double e2 = 0.5 * (tr * tr - M.cwiseAbs2().sum());
    sum.point_max = std::max(sum.point_max, tr);
    sum.point_min = std::min(sum.point_min, e2 > 0.0 ? std::max(0.0, M.determinant()) / e2 : 0.0);
    if (options.elimination == PointElimination::kQR) {
      const Eigen::Matrix<double, 1, 5> a = EliminateByQR(J);
      sum.S.noalias() += a.transpose() * a;
    } else {
      sum.S += EliminateByNormalEquations(J);
    }
  }
  return sum;
}

}  // namespace

PoseUncertainty ComputePoseUncertainty(const Correspondences& matches, const Camera& camera0,
                                       const Camera& camera1, const PoseVector& theta,
                                       const std::vector<Eigen::Vector3d>& points,
                                       const PoseUncertaintyOptions& options) {
  options.Check();
  if (points.size() != matches.size())
    throw std::invalid_argument("ComputePoseUncertainty: one point per correspondence is required");
  PoseUncertainty out;
  out.information.setZero();
  out.covariance.setZero();
  out.inverse_variances.setZero();
  const int n = static_cast<int>(matches.size());
  out.dof = n - kNumPoseParams;
  if (n <= kNumPoseParams || !theta.allFinite()) return out;

  const SchurSum sum = SumPointSchurComplements(matches, camera0, camera1, theta, points, options);
  FinishPoseUncertainty(sum.S, sum.rss, sum.point_min, sum.point_max, options, &out);
  return out;
}

}  // namespace uafusion
