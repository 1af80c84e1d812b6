#include "uafusion/solvers/essential_five_point.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <complex>
#include <optional>

#include "uafusion/util/polynomial.h"

namespace uafusion {

namespace {

// Polynomials in (x, y, z): degree 1 over [x, y, z, 1], degree 2 over the ten monomials of the
// quotient basis [x^2, xy, xz, y^2, yz, z^2, x, y, z, 1], degree 3 over the ten cubic monomials
// [x^3, x^2y, x^2z, xy^2, xyz, xz^2, y^3, y^2z, yz^2, z^3] followed by those ten.
using Poly1 = Eigen::Matrix<double, 4, 1>;
using Poly2 = Eigen::Matrix<double, 10, 1>;
using Poly3 = Eigen::Matrix<double, 20, 1>;

struct Exponent {
  int x, y, z;
};
constexpr std::array<Exponent, 20> kMonomials = {
    {{3, 0, 0}, {2, 1, 0}, {2, 0, 1}, {1, 2, 0}, {1, 1, 1}, {1, 0, 2}, {0, 3, 0},
     {0, 2, 1}, {0, 1, 2}, {0, 0, 3}, {2, 0, 0}, {1, 1, 0}, {1, 0, 1}, {0, 2, 0},
     {0, 1, 1}, {0, 0, 2}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, 0}}};
constexpr int kDegree2Offset = 10;  // the degree <= 2 monomials start here in a Poly3
constexpr int kDegree1Offset = 16;  // ... and those of degree <= 1

int MonomialIndex(int x, int y, int z) {
  for (int i = 0; i < 20; ++i)
    if (kMonomials[i].x == x && kMonomials[i].y == y && kMonomials[i].z == z) return i;
  return -1;
}

// Where the product of two monomials lands, computed once.
struct ProductTables {
  int one_one[4][4];   // Poly1 x Poly1 -> index in a Poly2
  int two_one[10][4];  // Poly2 x Poly1 -> index in a Poly3
  ProductTables() {
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        const Exponent a = kMonomials[kDegree1Offset + i], b = kMonomials[kDegree1Offset + j];
        one_one[i][j] = MonomialIndex(a.x + b.x, a.y + b.y, a.z + b.z) - kDegree2Offset;
      }
    for (int i = 0; i < 10; ++i)
      for (int j = 0; j < 4; ++j) {
        const Exponent a = kMonomials[kDegree2Offset + i], b = kMonomials[kDegree1Offset + j];
        two_one[i][j] = MonomialIndex(a.x + b.x, a.y + b.y, a.z + b.z);
      }
  }
};
const ProductTables& Tables() {
  static const ProductTables tables;
  return tables;
}

Poly2 Multiply(const Poly1& a, const Poly1& b) {
  const ProductTables& t = Tables();
  Poly2 r = Poly2::Zero();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) r[t.one_one[i][j]] += a[i] * b[j];
  return r;
}

Poly3 Multiply(const Poly2& a, const Poly1& b) {
  const ProductTables& t = Tables();
  Poly3 r = Poly3::Zero();
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 4; ++j) r[t.two_one[i][j]] += a[i] * b[j];
  return r;
}

// The four null-space vectors of the 5x9 epipolar system as rows of a 4x9 matrix (X, Y, Z, W);
// false when the sample is degenerate (rank below 5).
bool EpipolarNullSpace(const std::array<Eigen::Vector3d, 5>& x0,
                       const std::array<Eigen::Vector3d, 5>& x1,
                       Eigen::Matrix<double, 4, 9>* basis) {
  Eigen::Matrix<double, 9, 5> At;  // column k: x1_k (x) x0_k, E row-major
  for (int k = 0; k < 5; ++k)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) At(3 * i + j, k) = x1[k][i] * x0[k][j];
  Eigen::ColPivHouseholderQR<Eigen::Matrix<double, 9, 5>> qr(At);
  qr.setThreshold(1e-10);
  if (qr.rank() < 5) return false;
  const Eigen::Matrix<double, 9, 9> Q = qr.householderQ();
  *basis = Q.rightCols<4>().transpose();
  return true;
}

// The ten cubic constraints on (x, y, z), one row each: det(E) and 2 E E^T E - tr(E E^T) E.
Eigen::Matrix<double, 10, 20> CubicConstraints(const Eigen::Matrix<double, 4, 9>& basis) {
  Poly1 E[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) E[i][j] = basis.col(3 * i + j);
  Poly2 EEt[3][3];  // symmetric: each entry below the diagonal is the one above it
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      EEt[i][j] =
          Multiply(E[i][0], E[j][0]) + Multiply(E[i][1], E[j][1]) + Multiply(E[i][2], E[j][2]);
      EEt[j][i] = EEt[i][j];
    }
  const Poly2 trace = EEt[0][0] + EEt[1][1] + EEt[2][2];
  Eigen::Matrix<double, 10, 20> M;
  M.row(0) = (Multiply(Poly2(Multiply(E[1][1], E[2][2]) - Multiply(E[1][2], E[2][1])), E[0][0]) -
              Multiply(Poly2(Multiply(E[1][0], E[2][2]) - Multiply(E[1][2], E[2][0])), E[0][1]) +
              Multiply(Poly2(Multiply(E[1][0], E[2][1]) - Multiply(E[1][1], E[2][0])), E[0][2]))
                 .transpose();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Poly3 c = -0.5 * Multiply(trace, E[i][j]);
      for (int k = 0; k < 3; ++k) c += Multiply(EEt[i][k], E[k][j]);
      M.row(1 + 3 * i + j) = c.transpose();
    }
  return M;
}

// Multiplication by x on the quotient basis [x^2, xy, xz, y^2, yz, z^2, x, y, z, 1], given each
// cubic monomial as a combination of the basis (cubic = -reduced * basis).
Eigen::Matrix<double, 10, 10> ActionMatrixOfX(const Eigen::Matrix<double, 10, 10>& reduced) {
  Eigen::Matrix<double, 10, 10> A = Eigen::Matrix<double, 10, 10>::Zero();
  A.topRows<6>() = -reduced.topRows<6>();  // x times x^2, xy, xz, y^2, yz, z^2: x^3 ... xz^2
  A(6, 0) = 1.0;                           // x * x = x^2
  A(7, 1) = 1.0;                           // x * y = xy
  A(8, 2) = 1.0;                           // x * z = xz
  A(9, 6) = 1.0;                           // x * 1 = x
  return A;
}

// The eigenvector of x = lambda is v = [x^2, xy, xz, y^2, yz, z^2, x, y, z, 1]: rows 0..5 of
// (A - lambda I) v = 0 are six linear equations in u = (y, z, y^2, yz, z^2). Solved in the
// least-squares sense; nullopt where they do not determine u.
std::optional<Eigen::Vector2d> YzForX(const Eigen::Matrix<double, 10, 10>& A, double x) {
  Eigen::Matrix<double, 6, 5> M;
  Eigen::Matrix<double, 6, 1> rhs;
  for (int i = 0; i < 6; ++i) {
    const auto a = A.row(i);
    auto c = [&](int j) { return a[j] - (i == j ? x : 0.0); };
    // v0 = x^2, v1 = x y, v2 = x z, v3 = y^2, v4 = yz, v5 = z^2, v6 = x, v7 = y, v8 = z, v9 = 1
    M(i, 0) = c(1) * x + c(7);  // y
    M(i, 1) = c(2) * x + c(8);  // z
    M(i, 2) = c(3);             // y^2
    M(i, 3) = c(4);             // yz
    M(i, 4) = c(5);             // z^2
    rhs[i] = -(c(0) * x * x + c(6) * x + c(9));
  }
  const Eigen::HouseholderQR<Eigen::Matrix<double, 6, 5>> qr(M);
  const auto R = qr.matrixQR().diagonal().cwiseAbs();
  if (!(R.minCoeff() > 1e-12 * R.maxCoeff())) return std::nullopt;
  const Eigen::Matrix<double, 5, 1> u = qr.solve(rhs);
  if (!u.allFinite()) return std::nullopt;
  return Eigen::Vector2d(u[0], u[1]);
}

// The real eigenvalues of the action matrix.
std::vector<double> RealEigenvalues(const Eigen::Matrix<double, 10, 10>& action,
                                    ActionEigenvalues method) {
  if (method == ActionEigenvalues::kSturm) {
    const Polynomial p = CharacteristicPolynomial(action);
    // A polynomial that overflowed says nothing: the eigen-decomposition then decides.
    if (std::all_of(p.begin(), p.end(), [](double c) { return std::isfinite(c); }))
      return RealRoots(p);
  }
  std::vector<double> real;
  const Eigen::EigenSolver<Eigen::Matrix<double, 10, 10>> eig(action, false);
  if (eig.info() != Eigen::Success) return real;
  for (int k = 0; k < 10; ++k) {
    const std::complex<double> lambda = eig.eigenvalues()[k];
    if (std::abs(lambda.imag()) <= 1e-8 * std::max(1.0, std::abs(lambda.real())))
      real.push_back(lambda.real());
  }
  return real;
}

}  // namespace

int SolveEssentialFivePoint(const std::array<Eigen::Vector3d, 5>& x0,
                            const std::array<Eigen::Vector3d, 5>& x1, EssentialMatrices* solutions,
                            ActionEigenvalues method) {
  solutions->clear();
  Eigen::Matrix<double, 4, 9> basis;
  if (!EpipolarNullSpace(x0, x1, &basis)) return 0;
  const Eigen::Matrix<double, 10, 20> M = CubicConstraints(basis);
  const Eigen::PartialPivLU<Eigen::Matrix<double, 10, 10>> lu(M.leftCols<10>());
  if (!(std::abs(lu.determinant()) > 0.0)) return 0;
  const Eigen::Matrix<double, 10, 10> reduced = lu.solve(M.rightCols<10>());
  if (!reduced.allFinite()) return 0;
  const Eigen::Matrix<double, 10, 10> action = ActionMatrixOfX(reduced);
  // Its real eigenvalues only: each is an x, and y, z follow from the first six rows of the action
  // matrix, linear in (y, z, y^2, yz, z^2) once x is known.
  for (const double x : RealEigenvalues(action, method)) {
    const std::optional<Eigen::Vector2d> yz = YzForX(action, x);
    if (!yz) continue;
    const double y = (*yz)[0], z = (*yz)[1];
    const Eigen::Matrix<double, 9, 1> e = x * basis.row(0).transpose() +
                                          y * basis.row(1).transpose() +
                                          z * basis.row(2).transpose() + basis.row(3).transpose();
    Eigen::Matrix3d E;
    E << e[0], e[1], e[2], e[3], e[4], e[5], e[6], e[7], e[8];
    if (!E.allFinite()) continue;
    solutions->push_back(E / E.norm());
  }
  return static_cast<int>(solutions->size());
}

}  // namespace uafusion
