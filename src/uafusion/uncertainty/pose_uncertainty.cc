#include "uafusion/uncertainty/pose_uncertainty.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <stdexcept>

#include "uafusion/uncertainty/reprojection_jacobian.h"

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

// cond(S), and an estimate of cond(Lambda): its spectrum spans at least that of S and of every
// point block (scaled like S).
void SetConditioning(const PoseMatrix& S, const SchurSum& sum, double scale,
                     const PoseUncertaintyOptions& options, PoseUncertainty* out) {
  const Eigen::SelfAdjointEigenSolver<PoseMatrix> raw(S, Eigen::EigenvaluesOnly);
  const double smin = raw.eigenvalues()[0], smax = raw.eigenvalues()[kNumPoseParams - 1];
  constexpr double kHuge = std::numeric_limits<double>::max();
  out->condition_number = smin > 0.0 ? smax / smin : kHuge;
  out->ill_conditioned = out->condition_number > options.ill_conditioned;
  const double full_max = std::max(smax, scale * sum.point_max);
  const double full_min = std::min(smin, scale * sum.point_min);
  out->full_condition_estimate = full_min > 0.0 ? full_max / full_min : kHuge;
  out->points_ill_conditioned = out->full_condition_estimate > options.points_ill_conditioned;
}

// The covariance as the pseudo-inverse of S over its observable eigen-directions (S scaled to
// unit diagonal first, so that the rank test does not depend on units), and the inverse
// variances, 0 for a parameter that moves along an unobservable direction.
void InvertOnObservableDirections(const PoseMatrix& S, const PoseUncertaintyOptions& options,
                                  PoseUncertainty* out) {
  const PoseVector d = S.diagonal();
  if ((d.array() <= 0.0).any()) out->rank_deficient = true;
  const PoseVector dinv = d.array().max(1e-300).sqrt().inverse();
  const PoseMatrix N = dinv.asDiagonal() * S * dinv.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<PoseMatrix> eig(N);
  const PoseVector ev = eig.eigenvalues();
  const double emax = ev.maxCoeff();
  PoseMatrix Ninv = PoseMatrix::Zero();
  PoseMatrix null_proj = PoseMatrix::Zero();
  for (int k = 0; k < kNumPoseParams; ++k) {
    const auto v = eig.eigenvectors().col(k);
    if (ev[k] > options.rank_tolerance * emax) {
      Ninv.noalias() += v * v.transpose() / ev[k];
    } else {
      out->rank_deficient = true;
      null_proj.noalias() += v * v.transpose();
    }
  }
  out->covariance = dinv.asDiagonal() * Ninv * dinv.asDiagonal();
  for (int i = 0; i < kNumPoseParams; ++i) {
    const bool unobservable = null_proj(i, i) > 1e-6 || d[i] <= 0.0;
    out->inverse_variances[i] = unobservable ? 0.0 : 1.0 / out->covariance(i, i);
  }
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
  PoseMatrix S = sum.S;
  if (!S.allFinite()) return out;
  S = 0.5 * (S + S.transpose());
  if (options.scale_by_residual_variance) {
    out.residual_variance = sum.rss / out.dof;
    if (!(out.residual_variance > 0.0)) return out;  // an exact fit carries no noise estimate
    S /= out.residual_variance;
  }
  out.information = S;
  const double scale = options.scale_by_residual_variance ? 1.0 / out.residual_variance : 1.0;
  SetConditioning(S, sum, scale, options, &out);
  InvertOnObservableDirections(S, options, &out);
  out.valid = out.covariance.allFinite() && out.inverse_variances.allFinite();
  return out;
}

}  // namespace uafusion
