#include "uafusion/fusion/bayes_fusion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace uafusion {
namespace {

double Wrap(double x) { return std::remainder(x, 2 * M_PI); }

// The double-precision reference, written the plain way (Eq. 4-5 with circular fusion).
void Reference(const double* tg, const double* lg, const double* td, const double* ld, double* tf,
               double* lf) {
  for (int j = 0; j < 5; ++j) {
    const double g = j == 0 ? tg[j] : td[j] + Wrap(tg[j] - td[j]);
    tf[j] = (lg[j] * g + ld[j] * td[j]) / (lg[j] + ld[j]);
    if (j > 0) tf[j] = Wrap(tf[j]);
    lf[j] = lg[j] + ld[j];
  }
}

TEST(BayesFusion, EqualsTheDoubleReference) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), decade(-2.0, 8.0);
  const int B = 200;
  torch::Tensor tg = torch::empty({B, 5}, torch::kFloat64), td = torch::empty_like(tg),
                lg = torch::empty_like(tg), ld = torch::empty_like(tg);
  for (int b = 0; b < B; ++b)
    for (int j = 0; j < 5; ++j) {
      tg[b][j] = j == 0 ? std::abs(angle(rng)) : angle(rng);
      td[b][j] = j == 0 ? std::abs(angle(rng)) : angle(rng);
      lg[b][j] = std::pow(10.0, decade(rng));
      ld[b][j] = std::pow(10.0, decade(rng));
    }
  for (auto dtype : {torch::kFloat64, torch::kFloat32}) {
    const FusedPose f = FusePose(tg.to(dtype), LogInverseVariance(lg).to(dtype), td.to(dtype),
                                 LogInverseVariance(ld).to(dtype));
    for (int b = 0; b < B; ++b) {
      double a[5], l[5], r[5], rl[5];
      for (int j = 0; j < 5; ++j) {
        a[j] = tg[b][j].item<double>(), l[j] = lg[b][j].item<double>();
        r[j] = td[b][j].item<double>(), rl[j] = ld[b][j].item<double>();
      }
      double tf[5], lf[5];
      Reference(a, l, r, rl, tf, lf);
      const double tol = dtype == torch::kFloat64 ? 1e-12 : 2e-6;
      for (int j = 0; j < 5; ++j) {
        EXPECT_NEAR(Wrap(f.theta[b][j].item<double>() - tf[j]), 0.0, tol * 4);
        EXPECT_NEAR(f.log_lambda[b][j].item<double>(), std::log(lf[j]), tol * 10);
      }
    }
  }
}

TEST(BayesFusion, CircularCasesNearPi) {
  // beta, yaw, pitch, roll on either side of +-pi, equal weights: the mean is at pi, not at 0.
  const double e = 0.02;
  torch::Tensor tg =
      torch::tensor({{1.0, M_PI - e, M_PI - e, -M_PI + e, M_PI - 2 * e}}, torch::kFloat64);
  torch::Tensor td = torch::tensor({{2.0, -M_PI + e, -M_PI + e, M_PI - e, -M_PI}}, torch::kFloat64);
  const torch::Tensor l = torch::zeros({1, 5}, torch::kFloat64);
  const FusedPose f = FusePose(tg, l, td, l);
  EXPECT_NEAR(f.theta[0][0].item<double>(), 1.5, 1e-12);  // alpha is not circular
  for (int j = 1; j < 4; ++j) EXPECT_NEAR(std::abs(f.theta[0][j].item<double>()), M_PI, 1e-12);
  EXPECT_NEAR(f.theta[0][4].item<double>(), M_PI - e, 1e-12);
  for (int j = 1; j < 5; ++j) {
    EXPECT_LE(f.theta[0][j].item<double>(), M_PI);
    EXPECT_GT(f.theta[0][j].item<double>(), -M_PI);
  }
}

TEST(BayesFusion, LimitsGiveOneSideOrTheOther) {
  const torch::Tensor tg = torch::tensor({{1.0, 0.5, 0.1, -0.2, 0.3}}, torch::kFloat64);
  const torch::Tensor td = torch::tensor({{1.4, 0.9, -0.1, 0.2, 0.0}}, torch::kFloat64);
  const torch::Tensor ld = torch::full({1, 5}, std::log(50.0), torch::kFloat64);
  // Geometry failed: lambda_g = 0 and the network passes through.
  const FusedPose none =
      FusePose(tg, LogInverseVariance(torch::zeros({1, 5}, torch::kFloat64)), td, ld);
  EXPECT_TRUE(torch::allclose(none.theta, td, 0, 1e-30));
  EXPECT_TRUE(torch::allclose(none.log_lambda, ld, 0, 1e-30));
  // lambda_d -> 0: geometry's pose.
  const FusedPose geo = FusePose(tg, ld, td, torch::full({1, 5}, kLogZero, torch::kFloat64));
  EXPECT_TRUE(torch::allclose(geo.theta, tg, 0, 1e-12));
}

TEST(BayesFusion, GradientsReachBothBranchesAndMatchFiniteDifferences) {
  torch::Tensor tg = torch::tensor({{1.0, 3.0, 0.1, -0.2, 3.1}}, torch::kFloat64);
  torch::Tensor lg = torch::tensor({{2.0, 1.0, 3.0, 0.5, 1.5}}, torch::kFloat64);
  torch::Tensor td =
      torch::tensor({{1.3, -3.0, -0.1, 0.2, -3.1}}, torch::kFloat64).requires_grad_();
  torch::Tensor ld = torch::tensor({{1.0, 2.0, 2.5, 1.0, 0.0}}, torch::kFloat64).requires_grad_();
  const torch::Tensor w = torch::tensor({{0.3, -0.7, 1.1, 0.4, -0.9}}, torch::kFloat64);
  auto objective = [&](const torch::Tensor& a, const torch::Tensor& b) {
    const FusedPose f = FusePose(tg, lg, a, b);
    return (f.theta * w).sum() + (f.log_lambda * w).sum();
  };
  objective(td, ld).backward();
  for (int which = 0; which < 2; ++which)
    for (int j = 0; j < 5; ++j) {
      const double h = 1e-6;
      torch::Tensor a = td.detach().clone(), b = ld.detach().clone();
      torch::Tensor& x = which ? b : a;
      x[0][j] += h;
      const double up = objective(a, b).item<double>();
      x[0][j] -= 2 * h;
      const double down = objective(a, b).item<double>();
      const double numeric = (up - down) / (2 * h);
      const double analytic = (which ? ld : td).grad()[0][j].item<double>();
      EXPECT_NEAR(analytic, numeric, 1e-6) << "param " << j << (which ? " log_lambda" : " theta");
      EXPECT_GT(std::abs(analytic), 1e-4);  // both branches get a gradient
    }
}

}  // namespace
}  // namespace uafusion
