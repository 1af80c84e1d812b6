#include "uafusion/util/polynomial.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace uafusion {

namespace {

// Horner's rule on the coefficients [c, c + n), the constant term first.
double Horner(const double* c, size_t n, double x) {
  double v = 0.0;
  for (size_t i = n; i-- > 0;) v = v * x + c[i];
  return v;
}

// The largest absolute coefficient: the scale below which a computed coefficient is rounding.
double Scale(const Polynomial& p) {
  double s = 0.0;
  for (double c : p) s = std::max(s, std::abs(c));
  return s;
}

// Drops leading coefficients that are rounding relative to `scale` (empty: the zero polynomial).
void Trim(Polynomial* p, double scale) {
  while (!p->empty() && std::abs(p->back()) <= 1e-13 * scale) p->pop_back();
}

Polynomial Derivative(const Polynomial& p) {
  Polynomial d(p.size() > 1 ? p.size() - 1 : 0);
  for (size_t i = 1; i < p.size(); ++i) d[i - 1] = static_cast<double>(i) * p[i];
  return d;
}

// The remainder of a / b (b's leading coefficient non-zero), by long division.
Polynomial Remainder(Polynomial a, const Polynomial& b) {
  const size_t m = b.size() - 1;
  for (size_t k = a.size(); k-- > m;) {
    const double q = a[k] / b[m];
    for (size_t j = 0; j <= m; ++j) a[k - m + j] -= q * b[j];
  }
  a.resize(m);
  return a;
}

// q scaled to a largest coefficient of 1: a positive factor, which keeps every sign the sequence
// counts, and keeps remainders from shrinking below what the rounding test can tell from zero.
Polynomial Normalized(Polynomial q) {
  const double scale = Scale(q);
  if (scale > 0.0)
    for (double& c : q) c /= scale;
  return q;
}

// p0 = p, p1 = p', p_{k+1} = -(p_{k-1} mod p_k), each normalized, until a remainder vanishes (to
// rounding of its dividend, whose largest coefficient is 1) or is a constant.
std::vector<Polynomial> SturmPolynomials(const Polynomial& p) {
  std::vector<Polynomial> s{Normalized(p), Normalized(Derivative(p))};
  while (s.back().size() > 1) {
    Polynomial r = Remainder(s[s.size() - 2], s.back());
    for (double& c : r) c = -c;
    Trim(&r, 1.0);
    if (r.empty()) break;  // p has a multiple root: the last term is their gcd
    s.push_back(Normalized(std::move(r)));
  }
  return s;
}

// The sequence in one array (the bisection evaluates all of it at each point): polynomial k's
// coefficients are coeffs[start[k] .. start[k + 1]).
struct SturmSequence {
  std::vector<double> coeffs;
  std::vector<int> start{0};
  explicit SturmSequence(const Polynomial& p) {
    for (const Polynomial& q : SturmPolynomials(p)) {
      coeffs.insert(coeffs.end(), q.begin(), q.end());
      start.push_back(static_cast<int>(coeffs.size()));
    }
  }
  // Sign changes of the sequence at x (zeros skipped).
  int SignChanges(double x) const {
    int changes = 0;
    double last = 0.0;
    for (size_t k = 0; k + 1 < start.size(); ++k) {
      const double v = Horner(&coeffs[start[k]], start[k + 1] - start[k], x);
      if (v == 0.0) continue;
      changes += last != 0.0 && (v > 0.0) != (last > 0.0);
      last = v;
    }
    return changes;
  }
};

// The root of p in (lo, hi) where p changes sign: Newton steps kept inside the bracket, and a
// bisection wherever a step would leave it or would be longer than half the step before (far
// from the root a degree-10 polynomial's Newton steps go a tenth of the way). It stops at a step
// or bracket below 1e-13 of max(1, |x|): absolute for roots below 1 in magnitude.
double PolishRoot(const Polynomial& p, const Polynomial& dp, double lo, double hi) {
  const bool rising = Evaluate(p, hi) > 0.0;  // p(lo) < 0 < p(hi), or the reverse
  double x = 0.5 * (lo + hi), last_step = hi - lo;
  for (int it = 0; it < 100; ++it) {
    const double f = Evaluate(p, x);
    if (f == 0.0) return x;
    ((f > 0.0) == rising ? hi : lo) = x;
    const double d = Evaluate(dp, x);
    double next = d != 0.0 ? x - f / d : lo - 1.0;
    if (!(next > lo && next < hi) || 2.0 * std::abs(next - x) > last_step) next = 0.5 * (lo + hi);
    last_step = std::abs(next - x);
    // 1e-13 relative: a step below it is rounding noise of f (Newton would only wander there).
    const double tolerance = 1e-13 * std::max(1.0, std::abs(x));
    if (last_step <= tolerance || hi - lo <= tolerance) return next;
    x = next;
  }
  return x;
}

// Whether p(x) is zero to rounding: below 1e-8 of the sum of its terms' magnitudes there. What a
// bracket that shrank to nothing must show before its midpoint is taken for a root (an even-order
// root, or a cluster), so that a count the rounding got wrong gives no spurious root.
bool VanishesAt(const Polynomial& p, double x) {
  double magnitude = 0.0;
  for (size_t i = p.size(); i-- > 0;) magnitude = magnitude * std::abs(x) + std::abs(p[i]);
  return std::abs(Evaluate(p, x)) <= 1e-8 * magnitude;
}

// Appends the distinct real roots in (a, b], of which the sequence counts `count` (> 0).
void Isolate(const SturmSequence& s, const Polynomial& p, const Polynomial& dp, double a, double b,
             int va, int vb, int depth, std::vector<double>* roots) {
  const int count = va - vb;
  if (count <= 0) return;
  const double fa = Evaluate(p, a), fb = Evaluate(p, b);
  if (count == 1 && fb == 0.0) {
    roots->push_back(b);
    return;
  }
  if (count == 1 && fa != 0.0 && (fa > 0.0) != (fb > 0.0)) {
    roots->push_back(PolishRoot(p, dp, a, b));
    return;
  }
  const double m = 0.5 * (a + b);
  if (depth > 100 || !(m > a && m < b)) {  // a cluster narrower than rounding: one root
    if (VanishesAt(p, m)) roots->push_back(m);
    return;
  }
  const int vm = s.SignChanges(m);
  Isolate(s, p, dp, a, m, va, vm, depth + 1, roots);
  Isolate(s, p, dp, m, b, vm, vb, depth + 1, roots);
}

// The real roots of a monic p of degree at least 2 (RealRoots' work once p is scaled).
std::vector<double> RealRootsOfMonic(const Polynomial& p) {
  // Fujiwara's bound: every root lies within 2 max_k |c_{n-k}|^(1/k) of 0, with the constant
  // term's share halved; far tighter than Cauchy's 1 + max |c_i|, so fewer bisections.
  const size_t n = p.size() - 1;
  double bound = 0.0;
  for (size_t k = 1; k <= n; ++k) {
    const double c = std::abs(p[n - k]) * (k == n ? 0.5 : 1.0);
    bound = std::max(bound, std::pow(c, 1.0 / static_cast<double>(k)));
  }
  bound = 2.0 * bound * (1.0 + 1e-12) + 1e-300;
  if (!std::isfinite(bound)) return {};  // overflowed coefficients: no root can be told
  const SturmSequence s(p);
  std::vector<double> roots;
  Isolate(s, p, Derivative(p), -bound, bound, s.SignChanges(-bound), s.SignChanges(bound), 0,
          &roots);
  return roots;
}

}  // namespace

double Evaluate(const Polynomial& p, double x) { return Horner(p.data(), p.size(), x); }

Polynomial CharacteristicPolynomial(const Eigen::MatrixXd& A) {
  if (A.rows() != A.cols()) throw std::invalid_argument("CharacteristicPolynomial: not square");
  const int n = static_cast<int>(A.rows());
  const Eigen::MatrixXd H =
      n > 2 ? Eigen::MatrixXd(Eigen::HessenbergDecomposition<Eigen::MatrixXd>(A).matrixH()) : A;
  // minors[k]: det(lambda I - H_k) of the leading k x k block; k = 0 is 1.
  std::vector<Polynomial> minors(n + 1);
  minors[0] = {1.0};
  for (int k = 1; k <= n; ++k) {
    Polynomial& p = minors[k];
    p.assign(k + 1, 0.0);
    for (int j = 0; j < k; ++j) {  // (lambda - h_kk) p_{k-1}
      p[j + 1] += minors[k - 1][j];
      p[j] -= H(k - 1, k - 1) * minors[k - 1][j];
    }
    double subdiagonal = 1.0;  // the product of h_{m,m-1} for m = i .. k-1
    for (int i = k - 1; i >= 1; --i) {
      subdiagonal *= H(i, i - 1);
      const double c = H(i - 1, k - 1) * subdiagonal;
      for (size_t j = 0; j < minors[i - 1].size(); ++j) p[j] -= c * minors[i - 1][j];
    }
  }
  return minors[n];
}

std::vector<double> RealRoots(const Polynomial& given) {
  Polynomial p = given;
  Trim(&p, 0.0);
  if (p.empty()) throw std::invalid_argument("RealRoots: the zero polynomial");
  if (p.size() == 1) return {};
  const double lead = p.back();
  for (double& c : p) c /= lead;
  if (p.size() == 2) return {-p[0]};
  // x = s y with s = |c_0|^(1/n): q(y) = p(s y) / s^n has constant and leading terms of magnitude
  // 1, which balances the coefficients of a polynomial whose roots span decades (the Sturm
  // sequence's signs are then far less often lost to rounding).
  const double n = static_cast<double>(p.size() - 1);
  double s = p[0] != 0.0 ? std::pow(std::abs(p[0]), 1.0 / n) : 1.0;
  if (!(std::isfinite(s) && s > 0.0)) s = 1.0;
  Polynomial q(p.size());
  double power = 1.0;
  for (size_t i = 0; i < p.size(); ++i, power *= s) q[i] = p[i] * power;
  const double lead_q = q.back();
  for (double& c : q) c /= lead_q;
  std::vector<double> roots = RealRootsOfMonic(q);
  for (double& y : roots) y *= s;
  return roots;
}

}  // namespace uafusion
