#include "uafusion/refine/two_view_lm.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "uafusion/geometry/reprojection_jacobian.h"
#include "uafusion/refine/ba_solve.h"
#include "uafusion/refine/robust_loss.h"
#include "uafusion/util/timer.h"

namespace uafusion {

namespace {

// Ceres' defaults for its Levenberg-Marquardt trust region (ceres::Solver::Options).
constexpr double kInitialRadius = 1e4;
constexpr double kMaxRadius = 1e16;
constexpr double kMinRadius = 1e-32;
constexpr double kMinRelativeDecrease = 1e-3;
constexpr double kMinDiagonal = 1e-6;
constexpr double kMaxDiagonal = 1e32;
constexpr int kMaxConsecutiveInvalidSteps = 5;

using PointPoseBlock = Eigen::Matrix<double, 3, kNumPoseParams>;

// What the solver moves: theta additively (as Ceres' plain parameter blocks) and the points.
struct Parameters {
  PoseVector theta;
  std::vector<Eigen::Vector3d> points;
  double Norm() const {
    double s = theta.squaredNorm();
    for (const auto& X : points) s += X.squaredNorm();
    return std::sqrt(s);
  }
};

// The robustified normal equations at one point, the point blocks kept apart:
// H = [A, E^T; E, diag(B)], g = (g_pose, g_point).
struct NormalEquations {
  PoseMatrix A = PoseMatrix::Zero();
  PoseVector g_pose = PoseVector::Zero();
  std::vector<Eigen::Matrix3d> B;
  std::vector<PointPoseBlock> E;
  std::vector<Eigen::Vector3d> g_point;
  double GradientMaxNorm() const {
    double m = g_pose.cwiseAbs().maxCoeff();
    for (const auto& g : g_point) m = std::max(m, g.cwiseAbs().maxCoeff());
    return m;
  }
};

// Ceres' Jacobi scaling, fixed at the first linearization: 1 / (1 + column norm) per unknown.
struct ColumnScaling {
  PoseVector pose;
  std::vector<Eigen::Vector3d> point;
};

struct Step {
  PoseVector d_theta;
  std::vector<Eigen::Vector3d> d_points;
  double model_decrease = 0.0;  // the Gauss-Newton model's predicted cost decrease
  bool valid = false;
  std::vector<Eigen::Matrix3d> B_inv;  // workspace: the damped point blocks' inverses
};

struct Problem {
  const Correspondences& matches;
  const Camera& c0;
  const Camera& c1;
  const TwoViewBAOptions& options;
};

// 0.5 * sum of rho(|r_i|^2); infinity where a residual is not finite (Ceres' failed evaluation).
double Cost(const Problem& p, const Parameters& x) {
  const ReprojectionJacobianEvaluator evaluate(p.c0, p.c1, x.theta);
  double cost = 0.0;
  for (size_t i = 0; i < x.points.size(); ++i) {
    const Eigen::Vector4d r = evaluate.Residual(x.points[i], p.matches.x0[i], p.matches.x1[i]);
    cost += 0.5 * EvaluateRobustLoss(p.options.loss, p.options.loss_scale_px, r.squaredNorm()).rho;
  }
  return std::isfinite(cost) ? cost : std::numeric_limits<double>::infinity();
}

// Each point's residuals and Jacobian weighted by rho'(s): Ceres' corrector for these losses,
// whose rho'' <= 0 makes it the plain square-root weight.
// The buffers are kept from call to call: at n = 2000 each is above glibc's mmap threshold, and
// allocating them anew every iteration costs page faults that take longer than the arithmetic.
void Linearize(const Problem& p, const Parameters& x, NormalEquations* out) {
  const size_t n = x.points.size();
  NormalEquations& ne = *out;
  ne.A.setZero();
  ne.g_pose.setZero();
  ne.B.resize(n);
  ne.E.resize(n);
  ne.g_point.resize(n);
  const ReprojectionJacobianEvaluator jacobian(p.c0, p.c1, x.theta);
  for (size_t i = 0; i < n; ++i) {
    const PointJacobian J = jacobian(x.points[i], p.matches.x0[i], p.matches.x1[i]);
    const double w =
        EvaluateRobustLoss(p.options.loss, p.options.loss_scale_px, J.residual.squaredNorm()).rho1;
    const Eigen::Matrix<double, 5, 2> Jp = J.d_pose.bottomRows<2>().transpose();  // rows 0-1: 0
    ne.A.noalias() += w * Jp * Jp.transpose();
    ne.g_pose.noalias() += w * Jp * J.residual.tail<2>();
    ne.B[i].noalias() = w * J.d_point.transpose() * J.d_point;
    ne.E[i].noalias() = w * J.d_point.bottomRows<2>().transpose() * Jp.transpose();
    ne.g_point[i].noalias() = w * J.d_point.transpose() * J.residual;
  }
}

ColumnScaling JacobiScaling(const NormalEquations& ne) {
  const auto scale = [](const auto& diagonal) {
    return (1.0 + diagonal.array().sqrt()).inverse().matrix().eval();
  };
  ColumnScaling c;
  c.pose = scale(ne.A.diagonal());
  for (const auto& B : ne.B) c.point.push_back(scale(B.diagonal()));
  return c;
}

// Levenberg-Marquardt's damping of one block, in Ceres' units: the scaled Jacobian's diagonal,
// clamped, over the radius, taken back to the unscaled unknowns.
template <typename Vector>
Vector Damping(const Vector& diagonal, const Vector& scale, double radius) {
  const Vector s2 = scale.cwiseAbs2();
  return (s2.cwiseProduct(diagonal).cwiseMax(kMinDiagonal).cwiseMin(kMaxDiagonal).array() /
          (radius * s2.array()))
      .matrix();
}

// The predicted decrease -(g . d + 0.5 d^T H d), with H undamped.
double ModelDecrease(const NormalEquations& ne, const Step& s) {
  double gd = ne.g_pose.dot(s.d_theta);
  double dHd = s.d_theta.dot(ne.A * s.d_theta);
  for (size_t i = 0; i < ne.B.size(); ++i) {
    const Eigen::Vector3d& dp = s.d_points[i];
    gd += ne.g_point[i].dot(dp);
    dHd += dp.dot(ne.B[i] * dp) + 2.0 * dp.dot(ne.E[i] * s.d_theta);
  }
  return -(gd + 0.5 * dHd);
}

// Solves the damped system with the points eliminated: (A - E^T B^-1 E) d_theta = -g_pose +
// E^T B^-1 g_point, then d_point = -B^-1 (g_point + E d_theta) point by point.
void SolveDamped(const NormalEquations& ne, const ColumnScaling& c, double radius, Step* out) {
  const size_t n = ne.B.size();
  Step& step = *out;
  step.valid = false;
  PoseMatrix S = ne.A;
  S.diagonal() += Damping<PoseVector>(ne.A.diagonal(), c.pose, radius);
  PoseVector v = -ne.g_pose;
  std::vector<Eigen::Matrix3d>& B_inv = step.B_inv;
  B_inv.resize(n);
  for (size_t i = 0; i < n; ++i) {
    Eigen::Matrix3d B = ne.B[i];
    B.diagonal() += Damping<Eigen::Vector3d>(ne.B[i].diagonal(), c.point[i], radius);
    B_inv[i] = B.inverse();
    const PointPoseBlock BinvE = B_inv[i] * ne.E[i];
    S.noalias() -= ne.E[i].transpose() * BinvE;
    v.noalias() += BinvE.transpose() * ne.g_point[i];
  }
  const Eigen::LDLT<PoseMatrix> ldlt(S);
  if (ldlt.info() != Eigen::Success) return;
  step.d_theta = ldlt.solve(v);
  step.d_points.resize(n);
  for (size_t i = 0; i < n; ++i)
    step.d_points[i] = -B_inv[i] * (ne.g_point[i] + ne.E[i] * step.d_theta);
  step.model_decrease = ModelDecrease(ne, step);
  bool finite = step.d_theta.allFinite();
  for (const auto& d : step.d_points) finite = finite && d.allFinite();
  step.valid = finite && step.model_decrease > 0.0;
}

void Plus(const Parameters& x, const Step& s, Parameters* y) {
  y->theta = x.theta + s.d_theta;
  y->points.resize(x.points.size());
  for (size_t i = 0; i < x.points.size(); ++i) y->points[i] = x.points[i] + s.d_points[i];
}

double StepNorm(const Step& s) {
  double q = s.d_theta.squaredNorm();
  for (const auto& d : s.d_points) q += d.squaredNorm();
  return std::sqrt(q);
}

// Ceres' Levenberg-Marquardt radius: grows with a good step, halves (then quarters, ...) on a
// rejected one.
struct TrustRegion {
  double radius = kInitialRadius;
  double decrease_factor = 2.0;
  void Accept(double quality) {
    radius =
        std::min(kMaxRadius, radius / std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * quality - 1.0, 3)));
    decrease_factor = 2.0;
  }
  void Reject() {
    radius /= decrease_factor;
    decrease_factor *= 2.0;
  }
};

struct Outcome {
  std::string termination = "NO_CONVERGENCE";
  std::string message;
  int iterations = 0;
};

Outcome Stop(std::string termination, std::string message, int iterations) {
  return {std::move(termination), std::move(message), iterations};
}

// The trust-region loop, in the order Ceres' TrustRegionMinimizer tests its stopping rules.
// x and *cost are the last accepted point and its cost. Like Ceres, an iteration that ends the
// solve on a tolerance or a run of invalid steps is not counted.
Outcome Minimize(const Problem& p, Parameters* x, double* cost) {
  const TwoViewBAOptions& o = p.options;
  NormalEquations ne;
  Linearize(p, *x, &ne);
  const ColumnScaling scaling = JacobiScaling(ne);
  if (ne.GradientMaxNorm() <= o.gradient_tolerance)
    return Stop("CONVERGENCE", "Gradient tolerance reached.", 0);
  TrustRegion region;
  Step step;
  Parameters candidate;
  int invalid_in_a_row = 0;
  for (int iteration = 1;; ++iteration) {
    bool accepted = false;
    SolveDamped(ne, scaling, region.radius, &step);
    if (!step.valid) {
      if (++invalid_in_a_row >= kMaxConsecutiveInvalidSteps)
        return Stop("FAILURE", "Too many consecutive invalid steps.", iteration - 1);
      region.Reject();
    } else {
      invalid_in_a_row = 0;
      Plus(*x, step, &candidate);
      const double candidate_cost = Cost(p, candidate);
      if (StepNorm(step) <= o.parameter_tolerance * (x->Norm() + o.parameter_tolerance))
        return Stop("CONVERGENCE", "Parameter tolerance reached.", iteration - 1);
      if (std::abs(*cost - candidate_cost) <= o.function_tolerance * *cost)
        return Stop("CONVERGENCE", "Function tolerance reached.", iteration - 1);
      const double quality = (*cost - candidate_cost) / step.model_decrease;
      accepted = std::isfinite(candidate_cost) && quality > kMinRelativeDecrease;
      if (accepted) {
        std::swap(*x, candidate);
        *cost = candidate_cost;
        region.Accept(quality);
        Linearize(p, *x, &ne);
      } else {
        region.Reject();
      }
    }
    if (iteration >= o.max_iterations)
      return Stop("NO_CONVERGENCE", "Maximum number of iterations reached.", iteration);
    if (accepted && ne.GradientMaxNorm() <= o.gradient_tolerance)
      return Stop("CONVERGENCE", "Gradient tolerance reached.", iteration);
    if (region.radius < kMinRadius)
      return Stop("CONVERGENCE", "Minimum trust region radius reached.", iteration);
  }
}

}  // namespace

TwoViewBAResult SolveTwoViewLm(const Correspondences& matches, const Camera& camera0,
                               const Camera& camera1, const PoseVector& theta_init,
                               const std::vector<Eigen::Vector3d>& points_init,
                               const TwoViewBAOptions& options) {
  const Timer timer;
  const Problem problem{matches, camera0, camera1, options};
  Parameters x{theta_init, points_init};
  double cost = Cost(problem, x);
  TwoViewBAResult result;
  TwoViewBAReport& rep = result.report;
  rep.solver = ToString(BaSolver::kSchurLm);
  rep.initial_cost = cost;
  const Outcome out = std::isfinite(cost)
                          ? Minimize(problem, &x, &cost)
                          : Stop("FAILURE", "Residual evaluation failed at the start.", 0);
  rep.termination = out.termination;
  rep.message = out.message;
  rep.iterations = out.iterations;
  rep.final_cost = cost;
  const double rotation[3] = {x.theta[kYaw], x.theta[kPitch], x.theta[kRoll]};
  const double translation[2] = {x.theta[kAlpha], x.theta[kBeta]};
  result.theta = CanonicalTheta(rotation, translation);
  result.points = std::move(x.points);
  rep.converged =
      out.termination == "CONVERGENCE" && std::isfinite(cost) && result.theta.allFinite();
  rep.time_ms = timer.ElapsedMs();
  return result;
}

}  // namespace uafusion
