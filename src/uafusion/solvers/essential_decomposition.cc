#include "uafusion/solvers/essential_decomposition.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>

#include "uafusion/geometry/skew.h"

namespace uafusion {

std::array<RelativePose, 4> DecomposeEssential(const Eigen::Matrix3d& E) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU(), V = svd.matrixV();
  if (U.determinant() < 0) U = -U;
  if (V.determinant() < 0) V = -V;
  Eigen::Matrix3d W;
  W << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Eigen::Matrix3d Ra = U * W * V.transpose(), Rb = U * W.transpose() * V.transpose();
  const Eigen::Vector3d t = U.col(2).normalized();
  return {RelativePose{Ra, t}, RelativePose{Ra, -t}, RelativePose{Rb, t}, RelativePose{Rb, -t}};
}

std::array<RelativePose, 4> DecomposeExactEssential(const Eigen::Matrix3d& E) {
  const double norm2 = E.squaredNorm();
  if (!(norm2 > 0.0)) return DecomposeEssential(E);
  const Eigen::Matrix3d Es = E * std::sqrt(2.0 / norm2);
  Eigen::Matrix3d cof;  // the cofactor matrix: column j is the cross product of the other two
  cof.col(0) = Es.col(1).cross(Es.col(2));
  cof.col(1) = Es.col(2).cross(Es.col(0));
  cof.col(2) = Es.col(0).cross(Es.col(1));
  Eigen::Index j = 0;
  cof.colwise().squaredNorm().maxCoeff(&j);
  const Eigen::Vector3d t = cof.col(j).normalized();
  const Eigen::Matrix3d tE = Skew(t) * Es;
  const Eigen::Matrix3d Ra = cof - tE, Rb = cof + tE;
  return {RelativePose{Ra, t}, RelativePose{Ra, -t}, RelativePose{Rb, t}, RelativePose{Rb, -t}};
}

bool InFrontOfBoth(const RelativePose& p, const Eigen::Vector3d& x0, const Eigen::Vector3d& x1,
                   double max_depth) {
  Eigen::Matrix<double, 3, 2> A;
  A.col(0) = p.R * x0;
  A.col(1) = -x1;
  const Eigen::Matrix2d AtA = A.transpose() * A;
  const double det = AtA.determinant();
  if (!(std::abs(det) > 1e-12 * AtA.squaredNorm())) return false;  // parallel rays
  const Eigen::Vector2d d = AtA.inverse() * (A.transpose() * -p.t);
  return d[0] > 0.0 && d[1] > 0.0 && d[0] < max_depth && d[1] < max_depth;
}

RelativePose MostPointsInFront(const Eigen::Matrix3d& E, const std::vector<Eigen::Vector3d>& x0,
                               const std::vector<Eigen::Vector3d>& x1,
                               const std::vector<bool>& mask, double max_depth,
                               std::vector<bool>* in_front) {
  RelativePose best;
  int best_count = -1;
  std::vector<bool> m(x0.size());
  for (const RelativePose& p : DecomposeEssential(E)) {
    int count = 0;
    for (size_t i = 0; i < x0.size(); ++i) {
      m[i] = mask[i] && InFrontOfBoth(p, x0[i], x1[i], max_depth);
      count += m[i];
    }
    if (count > best_count) {
      best_count = count;
      best = p;
      *in_front = m;
    }
  }
  return best;
}

}  // namespace uafusion
