// Real polynomials in one variable: the characteristic polynomial of a small square matrix, and
// the real roots of a polynomial by Sturm sequences. What the 5-point solver needs in place of a
// general eigen-decomposition of its 10x10 action matrix (only the real eigenvalues are wanted,
// and isolating them costs a fraction of the QR iterations; as PoseLib's and Nister's solvers do).
// Written by hand: neither Eigen nor a Debian package offers a real-root finder by Sturm sequences
// (Eigen's unsupported PolynomialSolver and GSL both go through the companion matrix's
// eigenvalues).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace uafusion {

// Coefficients from the constant term up: c[0] + c[1] x + ... + c[n] x^n.
using Polynomial = std::vector<double>;

// det(lambda I - A), monic, degree A.rows(); through A's Hessenberg form (Householder, stable) and
// the recurrence on its leading principal minors. A must be square.
Polynomial CharacteristicPolynomial(const Eigen::MatrixXd& A);

// The real roots of p in increasing order, each once (a multiple root is reported once, to about
// the square root of the precision), simple roots to about 1e-13 of max(1, |root|). Isolated by a
// Sturm sequence and bisection, polished by bisection-safeguarded Newton steps, after scaling x so
// that the constant and leading terms have magnitude 1. Leading zero coefficients are dropped; a
// constant has no roots; the zero polynomial throws; coefficients that overflow give no roots.
std::vector<double> RealRoots(const Polynomial& p);

// p(x) by Horner's rule.
double Evaluate(const Polynomial& p, double x);

}  // namespace uafusion
