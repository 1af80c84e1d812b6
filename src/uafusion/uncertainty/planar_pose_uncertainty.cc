#include "uafusion/uncertainty/planar_pose_uncertainty.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <limits>
#include <stdexcept>

#include "uafusion/geometry/reprojection_jacobian.h"
#include "uafusion/uncertainty/information_inverse.h"

namespace uafusion {

namespace {

using GlobalJacobian = Eigen::Matrix<double, 4, 8>;  // d r / d (theta, m)
using GlobalMatrix = Eigen::Matrix<double, 8, 8>;

// d r / d (theta, m) and d r / d u of one point X = ray / (m . ray) on the plane, from the
// free-point Jacobian by the chain rule.
void PlanarPointJacobian(const PointJacobian& J, const Eigen::Vector3d& X, const Eigen::Vector3d& m,
                         GlobalJacobian* d_global, Eigen::Matrix<double, 4, 2>* d_u) {
  const double inverse_depth = 1.0 / X.z();  // m . ray, with ray = X / X.z
  // dX/dm = -ray ray^T / (m . ray)^2 = -X X^T;  dX/du_j = (e_j - X m_j) / (m . ray).
  const Eigen::Matrix3d dX_dm = -X * X.transpose();
  Eigen::Matrix<double, 3, 2> dX_du = Eigen::Matrix<double, 3, 2>::Identity();
  dX_du -= X * m.head<2>().transpose();
  dX_du /= inverse_depth;
  d_global->leftCols<5>() = J.d_pose;
  d_global->rightCols<3>() = J.d_point * dX_dm;
  *d_u = J.d_point * dX_du;
}

}  // namespace

PoseUncertainty ComputePlanarPoseUncertainty(const Correspondences& matches, const Camera& camera0,
                                             const Camera& camera1, const PoseVector& theta,
                                             const Eigen::Vector3d& plane,
                                             const std::vector<Eigen::Vector3d>& points,
                                             const PoseUncertaintyOptions& options) {
  options.Check();
  if (points.size() != matches.size())
    throw std::invalid_argument(
        "ComputePlanarPoseUncertainty: one point per correspondence is required");
  PoseUncertainty out;
  const int n = static_cast<int>(matches.size());
  out.dof = 2 * n - kNumPoseParams - 3;
  if (out.dof <= 0 || !theta.allFinite() || !plane.allFinite()) return out;

  const ReprojectionJacobianEvaluator jacobian(camera0, camera1, theta);
  GlobalMatrix S8 = GlobalMatrix::Zero();
  double rss = 0.0, point_max = 0.0, point_min = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const PointJacobian J = jacobian(points[i], matches.x0[i], matches.x1[i]);
    GlobalJacobian A;
    Eigen::Matrix<double, 4, 2> B;
    PlanarPointJacobian(J, points[i], plane, &A, &B);
    rss += J.residual.squaredNorm();
    const Eigen::Matrix2d M = B.transpose() * B;  // eigenvalues of a 2x2 in closed form
    const double half_tr = 0.5 * M.trace();
    const double gap = std::sqrt(std::max(0.0, half_tr * half_tr - M.determinant()));
    point_max = std::max(point_max, half_tr + gap);
    point_min = std::min(point_min, half_tr - gap);
    // The part of the residual the point cannot absorb: the left null space of B (4x2).
    const Eigen::HouseholderQR<Eigen::Matrix<double, 4, 2>> qr(B);
    const Eigen::Matrix4d Q = qr.householderQ();
    const Eigen::Matrix<double, 2, 8> a = Q.rightCols<2>().transpose() * A;
    S8.noalias() += a.transpose() * a;
  }
  // Eliminate the plane.
  const Eigen::LDLT<Eigen::Matrix3d> plane_block(S8.bottomRightCorner<3, 3>());
  if (plane_block.info() != Eigen::Success || !(plane_block.vectorD().minCoeff() > 0.0)) return out;
  const PoseMatrix S = S8.topLeftCorner<5, 5>() -
                       S8.topRightCorner<5, 3>() * plane_block.solve(S8.bottomLeftCorner<3, 5>());
  FinishPoseUncertainty(S, rss, point_min, point_max, options, &out);
  return out;
}

}  // namespace uafusion
