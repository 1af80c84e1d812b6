#include "uafusion/geometry/reprojection_jacobian.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <random>

#include "uafusion/refine/reprojection_cost.h"

namespace uafusion {
namespace {

TEST(ReprojectionJacobian, MatchesCentralFiniteDifferencesAndCeresAutodiff) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Camera c0{520, 515, 320, 240}, c1{610, 600, 300, 250};
  for (int trial = 0; trial < 200; ++trial) {
    PoseVector theta;
    theta << 0.2 + 2.7 * (0.5 + 0.5 * u(rng)), M_PI * u(rng), 0.3 * u(rng), 0.3 * u(rng),
        0.3 * u(rng);
    // Each vector's last coordinate drawn first: see util/random.h.
    const double z = 5 + 2 * u(rng), y = u(rng);
    const Eigen::Vector3d X(u(rng), y, z);
    const double y0 = 200 + 50 * u(rng);
    const Eigen::Vector2d x0(300 + 50 * u(rng), y0);
    const double y1 = 210 + 50 * u(rng);
    const Eigen::Vector2d x1(310 + 50 * u(rng), y1);
    const PointJacobian J = ReprojectionJacobian(c0, c1, theta, X, x0, x1);

    // Central differences on the functor itself.
    const TwoViewReprojectionCost cost(c0, c1, x0, x1);
    auto eval = [&](const PoseVector& th, const Eigen::Vector3d& p) {
      const double rot[3] = {th[kYaw], th[kPitch], th[kRoll]}, tr[2] = {th[kAlpha], th[kBeta]};
      Eigen::Vector4d r;
      cost(rot, tr, p.data(), r.data());
      return r;
    };
    ASSERT_TRUE(J.residual.isApprox(eval(theta, X), 1e-12));
    const double h = 1e-6;
    for (int k = 0; k < 5; ++k) {
      PoseVector a = theta, b = theta;
      a[k] += h;
      b[k] -= h;
      const Eigen::Vector4d fd = (eval(a, X) - eval(b, X)) / (2 * h);
      ASSERT_LT((fd - J.d_pose.col(k)).norm(), 1e-5 * (1 + fd.norm())) << "pose param " << k;
    }
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d a = X, b = X;
      a[k] += h;
      b[k] -= h;
      const Eigen::Vector4d fd = (eval(theta, a) - eval(theta, b)) / (2 * h);
      ASSERT_LT((fd - J.d_point.col(k)).norm(), 1e-5 * (1 + fd.norm())) << "point coord " << k;
    }

    // Ceres' autodiff of the same functor, to machine precision.
    std::unique_ptr<ceres::CostFunction> cf(TwoViewReprojectionCost::Create(c0, c1, x0, x1));
    const double rot[3] = {theta[kYaw], theta[kPitch], theta[kRoll]},
                 tr[2] = {theta[kAlpha], theta[kBeta]};
    const double* params[3] = {rot, tr, X.data()};
    double r[4], jr[12], jt[8], jx[12];
    double* jac[3] = {jr, jt, jx};
    ASSERT_TRUE(cf->Evaluate(params, r, jac));
    for (int row = 0; row < 4; ++row) {
      for (int k = 0; k < 3; ++k)
        ASSERT_NEAR(jr[row * 3 + k], J.d_pose(row, kYaw + k),
                    1e-9 * (1 + std::abs(jr[row * 3 + k])));
      for (int k = 0; k < 2; ++k)
        ASSERT_NEAR(jt[row * 2 + k], J.d_pose(row, kAlpha + k),
                    1e-9 * (1 + std::abs(jt[row * 2 + k])));
      for (int k = 0; k < 3; ++k)
        ASSERT_NEAR(jx[row * 3 + k], J.d_point(row, k), 1e-9 * (1 + std::abs(jx[row * 3 + k])));
    }
  }
}

}  // namespace
}  // namespace uafusion
