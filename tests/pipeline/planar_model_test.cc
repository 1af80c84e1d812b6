#include "uafusion/pipeline/planar_model.h"

#include <gtest/gtest.h>

#include <cmath>

namespace uafusion {
namespace {

std::vector<Eigen::Vector4d> Residuals(int n, double each) {
  return std::vector<Eigen::Vector4d>(n, Eigen::Vector4d::Constant(each));
}

TEST(Gric, AddsTheCappedResidualsAndTheModelsComplexity) {
  // 10 matches, residual^2 / sigma^2 = 4 * 0.25 = 1 each; d = 3, k = 5.
  const double g = Gric(Residuals(10, 0.5), 1.0, 3, 5);
  EXPECT_NEAR(g, 10.0 + std::log(4.0) * 3 * 10 + std::log(40.0) * 5, 1e-9);
  // A gross residual costs the cap lambda3 (r - d) = 2 (4 for d = 2), not its square.
  EXPECT_NEAR(Gric(Residuals(10, 100.0), 1.0, 3, 5) - (std::log(4.0) * 30 + std::log(40.0) * 5),
              20.0, 1e-9);
  EXPECT_NEAR(Gric(Residuals(10, 100.0), 1.0, 2, 8) - (std::log(4.0) * 20 + std::log(40.0) * 8),
              40.0, 1e-9);
}

TEST(Gric, PrefersThePlaneWhenBothFitAndTheFreePointModelWhenManyPointsLeaveThePlane) {
  const int n = 300;
  // On a plane the free-point model absorbs one more degree of freedom a point: its chi^2 is n,
  // the plane's 2n (residual^2 of 1 and 2 sigma^2 a point).
  const double free_point = Gric(Residuals(n, 0.5), 1.0, 3, 5);
  const double plane = Gric(Residuals(n, std::sqrt(0.5)), 1.0, 2, 8);
  EXPECT_LT(plane, free_point);
  // A third of the points far off the plane: each costs the plane model its cap.
  std::vector<Eigen::Vector4d> off = Residuals(n, std::sqrt(0.5));
  for (int i = 0; i < n / 3; ++i) off[i] = Eigen::Vector4d::Constant(10.0);
  EXPECT_GT(Gric(off, 1.0, 2, 8), free_point);
}

}  // namespace
}  // namespace uafusion
