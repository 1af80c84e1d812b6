#include "uafusion/util/polynomial.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace uafusion {
namespace {

// The monic polynomial with these real roots, times x^2 + 1 (two complex roots) if asked.
Polynomial FromRoots(const std::vector<double>& roots, bool complex_pair) {
  Polynomial p{1.0};
  auto times = [&p](const Polynomial& q) {
    Polynomial r(p.size() + q.size() - 1, 0.0);
    for (size_t i = 0; i < p.size(); ++i)
      for (size_t j = 0; j < q.size(); ++j) r[i + j] += p[i] * q[j];
    p = r;
  };
  for (double r : roots) times({-r, 1.0});
  if (complex_pair) times({1.0, 0.0, 1.0});
  return p;
}

TEST(RealRoots, FindsEveryRealRootAndNoComplexOne) {
  const std::vector<double> truth{-3.5, -1.0, 0.2, 2.0, 7.25};
  for (bool pair : {false, true}) {
    const std::vector<double> roots = RealRoots(FromRoots(truth, pair));
    ASSERT_EQ(roots.size(), truth.size()) << "with the complex pair: " << pair;
    for (size_t i = 0; i < truth.size(); ++i) EXPECT_NEAR(roots[i], truth[i], 1e-11);
  }
}

TEST(RealRoots, ScaledCoefficientsAndAWideRangeOfRoots) {
  Polynomial p = FromRoots({1e-3, 1.0, 1e3}, true);
  for (double& c : p) c *= -42.0;  // the leading coefficient need not be 1
  const std::vector<double> roots = RealRoots(p);
  ASSERT_EQ(roots.size(), 3u);
  EXPECT_NEAR(roots[0], 1e-3, 1e-13);
  EXPECT_NEAR(roots[1], 1.0, 1e-12);
  EXPECT_NEAR(roots[2], 1e3, 1e-9);
}

TEST(RealRoots, MultipleAndClusteredRoots) {
  // (x - 1)^2 (x + 2): the double root is reported once.
  const std::vector<double> a = RealRoots(FromRoots({1.0, 1.0, -2.0}, false));
  ASSERT_EQ(a.size(), 2u);
  EXPECT_NEAR(a[0], -2.0, 1e-12);
  EXPECT_NEAR(a[1], 1.0, 1e-6);  // a double root is known to about sqrt(eps)
  // Two roots 1e-6 apart are two roots.
  const std::vector<double> b = RealRoots(FromRoots({0.5, 0.5 + 1e-6, 3.0}, false));
  ASSERT_EQ(b.size(), 3u);
  EXPECT_NEAR(b[1] - b[0], 1e-6, 1e-9);
}

TEST(RealRoots, LowDegreesAndTheZeroPolynomial) {
  EXPECT_TRUE(RealRoots({3.0}).empty());
  const std::vector<double> linear = RealRoots({6.0, -2.0});
  ASSERT_EQ(linear.size(), 1u);
  EXPECT_DOUBLE_EQ(linear[0], 3.0);
  EXPECT_TRUE(RealRoots({1.0, 0.0, 1.0}).empty());         // x^2 + 1
  EXPECT_EQ(RealRoots({-4.0, 0.0, 1.0, 0.0}).size(), 2u);  // trailing zero: x^2 - 4
  EXPECT_THROW(RealRoots({0.0, 0.0}), std::invalid_argument);
}

TEST(RealRoots, AZeroRootAndCoefficientsThatOverflow) {
  // x (x - 2) (x + 3): the constant term is 0, so no scaling.
  const std::vector<double> zero = RealRoots(FromRoots({0.0, 2.0, -3.0}, true));
  ASSERT_EQ(zero.size(), 3u);
  EXPECT_NEAR(zero[0], -3.0, 1e-12);
  EXPECT_NEAR(zero[1], 0.0, 1e-12);
  EXPECT_NEAR(zero[2], 2.0, 1e-12);
  // A leading coefficient so small that the monic form overflows: every root given is finite.
  for (double x : RealRoots({1.0, -3.0, 1e-320})) EXPECT_TRUE(std::isfinite(x));
}

TEST(CharacteristicPolynomial, IsTheDeterminantOfLambdaIMinusA) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int n : {1, 2, 3, 6, 10}) {
    Eigen::MatrixXd A(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A(i, j) = g(rng);
    const Polynomial p = CharacteristicPolynomial(A);
    ASSERT_EQ(p.size(), static_cast<size_t>(n + 1));
    EXPECT_DOUBLE_EQ(p.back(), 1.0);
    for (double lambda : {-2.0, -0.3, 0.0, 0.7, 3.0}) {
      const double det = (lambda * Eigen::MatrixXd::Identity(n, n) - A).determinant();
      EXPECT_NEAR(Evaluate(p, lambda), det, 1e-10 * (1.0 + std::abs(det))) << "n " << n;
    }
  }
  EXPECT_THROW(CharacteristicPolynomial(Eigen::MatrixXd::Zero(2, 3)), std::invalid_argument);
}

TEST(CharacteristicPolynomial, ItsRealRootsAreTheRealEigenvalues) {
  std::mt19937 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::MatrixXd A(10, 10);
    for (int i = 0; i < 10; ++i)
      for (int j = 0; j < 10; ++j) A(i, j) = g(rng);
    const Eigen::EigenSolver<Eigen::MatrixXd> eig(A, false);
    std::vector<double> real;
    for (int k = 0; k < 10; ++k)
      if (std::abs(eig.eigenvalues()[k].imag()) < 1e-9) real.push_back(eig.eigenvalues()[k].real());
    std::sort(real.begin(), real.end());
    const std::vector<double> roots = RealRoots(CharacteristicPolynomial(A));
    ASSERT_EQ(roots.size(), real.size()) << "trial " << trial;
    for (size_t k = 0; k < real.size(); ++k)
      EXPECT_NEAR(roots[k], real[k], 1e-8 * (1.0 + std::abs(real[k]))) << "trial " << trial;
  }
}

}  // namespace
}  // namespace uafusion
