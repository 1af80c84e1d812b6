#include "uafusion/estimators/lo_ransac.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>

#include "uafusion/estimators/sampson_error.h"
#include "uafusion/geometry/skew.h"
#include "uafusion/solvers/essential_decomposition.h"
#include "uafusion/solvers/essential_five_point.h"
#include "uafusion/util/timer.h"

namespace uafusion {

void LoRansacOptions::Check() const {
  if (!(threshold_px > 0.0)) throw std::invalid_argument("LoRansacOptions: threshold_px <= 0");
  if (!(confidence > 0.0 && confidence < 1.0))
    throw std::invalid_argument("LoRansacOptions: confidence must be in (0, 1)");
  if (min_iterations < 1 || max_iterations < min_iterations)
    throw std::invalid_argument("LoRansacOptions: need 1 <= min_iterations <= max_iterations");
  if (lo_rounds < 0 || lo_steps < 0)
    throw std::invalid_argument("LoRansacOptions: lo_rounds and lo_steps must be >= 0");
  if (!(lo_threshold_factor >= 1.0))
    throw std::invalid_argument("LoRansacOptions: lo_threshold_factor < 1");
  if (prosac_growth < 1) throw std::invalid_argument("LoRansacOptions: prosac_growth < 1");
}

int RansacIterationsNeeded(double inlier_ratio, int sample_size, double confidence,
                           int max_iterations) {
  const double all_inliers = std::pow(std::clamp(inlier_ratio, 0.0, 1.0), sample_size);
  if (all_inliers >= 1.0) return 1;
  const double denom = std::log1p(-all_inliers);
  if (!(denom < 0.0)) return max_iterations;
  const double k = std::ceil(std::log1p(-confidence) / denom);
  return k >= max_iterations ? max_iterations : std::max(1, static_cast<int>(k));
}

ProsacSampler::ProsacSampler(int n, int sample_size, int growth_limit, uint64_t seed,
                             bool progressive)
    : n_(n),
      m_(sample_size),
      prefix_(progressive ? sample_size : n),
      progressive_(progressive),
      state_(seed) {
  if (n < sample_size || sample_size < 1 || growth_limit < 1)
    throw std::invalid_argument("ProsacSampler: need n >= sample_size >= 1, growth_limit >= 1");
  // T_m: the expected number of the growth_limit samples drawn from the best m alone.
  T_n_ = growth_limit;
  for (int i = 0; i < m_; ++i) T_n_ *= static_cast<double>(m_ - i) / (n_ - i);
}

void ProsacSampler::DrawDistinct(int count, int from, std::vector<int>* sample) {
  // splitmix64: small, fast, and the same on every platform.
  auto next = [this]() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  while (static_cast<int>(sample->size()) < count) {
    const int k = static_cast<int>(next() % static_cast<uint64_t>(from));
    if (std::find(sample->begin(), sample->end(), k) == sample->end()) sample->push_back(k);
  }
}

void ProsacSampler::Draw(std::vector<int>* sample) {
  sample->clear();
  ++t_;
  if (progressive_ && t_ >= T_prime_ && prefix_ < n_) {  // grow the prefix by one match
    const double T_next = T_n_ * (prefix_ + 1.0) / (prefix_ + 1.0 - m_);
    T_prime_ += std::ceil(T_next - T_n_);
    T_n_ = T_next;
    ++prefix_;
  }
  if (!progressive_ || T_prime_ < t_ ||
      prefix_ == m_) {  // the prefix is used up: uniform within it
    DrawDistinct(m_, prefix_, sample);
  } else {  // the newest match of the prefix and m - 1 from the ones before it
    sample->push_back(prefix_ - 1);
    DrawDistinct(m_, prefix_ - 1, sample);
  }
}

namespace {

// The matches in the order the sampler draws from.
NormalizedCorrespondences InDrawOrder(const NormalizedCorrespondences& m,
                                      const std::vector<int>& order) {
  NormalizedCorrespondences p;
  p.scale = m.scale;
  p.x0.reserve(order.size());
  p.x1.reserve(order.size());
  for (int i : order) {
    p.x0.push_back(m.x0[i]);
    p.x1.push_back(m.x1[i]);
  }
  return p;
}

// A model's MSAC cost (the sum of min(d^2, threshold^2)) and its inliers (d within threshold).
struct MsacScore {
  double cost = 0.0;
  int inliers = 0;  // counted only where the sum was not cut short
};

// Stops once the sum passes `bound` (exact: every term is non-negative, so such a model cannot
// beat the best).
MsacScore Msac(const Eigen::Matrix3d& E, const NormalizedCorrespondences& p, double threshold,
               double bound = std::numeric_limits<double>::infinity()) {
  const double t2 = threshold * threshold;
  MsacScore s;
  for (size_t i = 0; i < p.x0.size(); ++i) {
    const double d2 = SquaredSampsonErrorPx(E, p.x0[i], p.x1[i], p.scale);
    s.inliers += d2 < t2;
    s.cost += std::min(d2, t2);
    if (s.cost > bound) return s;
  }
  return s;
}

std::vector<int> InlierIndices(const Eigen::Matrix3d& E, const NormalizedCorrespondences& p,
                               double threshold) {
  const double t2 = threshold * threshold;
  std::vector<int> in;
  for (size_t i = 0; i < p.x0.size(); ++i)
    if (SquaredSampsonErrorPx(E, p.x0[i], p.x1[i], p.scale) < t2) in.push_back(static_cast<int>(i));
  return in;
}

// The 2 directions orthogonal to t, on which a unit translation moves.
Eigen::Matrix<double, 3, 2> TangentBasis(const Eigen::Vector3d& t) {
  const Eigen::Vector3d a =
      std::abs(t.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = t.cross(a).normalized();
  B.col(1) = t.cross(B.col(0)).normalized();
  return B;
}

// The Gauss-Newton system of the Cauchy-weighted Sampson errors of `set` at (R, t), and their
// Cauchy cost sum of log(1 + (d / scale)^2) there, in one pass.
struct CauchySystem {
  Eigen::Matrix<double, 5, 5> JtJ = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 1> Jtr = Eigen::Matrix<double, 5, 1>::Zero();
  double cost = 0.0;
};
CauchySystem Linearize(const NormalizedCorrespondences& p, const std::vector<int>& set,
                       double scale, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                       const Eigen::Matrix<double, 3, 2>& B) {
  const Eigen::Matrix3d E = Skew(t) * R;
  const double inv_scale2 = 1.0 / (scale * scale);
  CauchySystem sys;
  // The cost as the log of running products of (1 + u): one log for dozens of matches instead
  // of a log1p each (u is the square of a few thresholds at most within the set; a product is
  // flushed past 1e200, so it cannot overflow).
  double product = 1.0;
  Eigen::Matrix<double, 1, 5> J;
  for (int i : set) {
    const double r = SampsonErrorPx(R, t, B, E, p.x0[i], p.x1[i], p.scale, &J);
    const double u = r * r * inv_scale2;
    const double w = 1.0 / (1.0 + u);
    const Eigen::Matrix<double, 1, 5> wJ = w * J;
    for (int col = 0; col < 5; ++col)  // the lower triangle: JtJ is symmetric
      for (int row = col; row < 5; ++row) sys.JtJ(row, col) += wJ[row] * J[col];
    sys.Jtr.noalias() += r * wJ.transpose();
    product *= 1.0 + u;
    if (product > 1e200) sys.cost += std::log(product), product = 1.0;
  }
  sys.cost += std::log(product);
  sys.JtJ.triangularView<Eigen::StrictlyUpper>() = sys.JtJ.transpose();
  return sys;
}

// Iteratively reweighted Gauss-Newton on the Cauchy cost of the Sampson errors of `set` (scale:
// the threshold), over rotation (3) and unit translation (2). The Cauchy weights keep the
// matches near the threshold from pulling as hard as a truncated least squares lets them. A step
// is kept only where the next linearization finds the cost lower; it stops once the decrease is
// below 1e-6 of the cost (the BA polishes the pose later: the local optimization is after the
// basin and its inliers, not the last digits).
void GaussNewton(const NormalizedCorrespondences& p, const std::vector<int>& set, int steps,
                 double scale, Eigen::Matrix3d* R, Eigen::Vector3d* t) {
  Eigen::Matrix<double, 3, 2> B = TangentBasis(*t);
  CauchySystem sys = Linearize(p, set, scale, *R, *t, B);
  for (int step = 0; step < steps; ++step) {
    sys.JtJ.diagonal() *= 1.0 + 1e-9;  // keeps a rank-deficient set from producing NaN
    const Eigen::Matrix<double, 5, 1> delta = sys.JtJ.ldlt().solve(-sys.Jtr);
    if (!delta.allFinite()) return;
    const Eigen::Vector3d omega = delta.head<3>();
    const Eigen::Matrix3d R_new =
        Eigen::AngleAxisd(omega.norm(),
                          omega.norm() > 0 ? omega.normalized() : Eigen::Vector3d::UnitX())
            .toRotationMatrix() *
        *R;
    const Eigen::Vector3d t_new = (*t + B * delta.tail<2>()).normalized();
    const Eigen::Matrix<double, 3, 2> B_new = TangentBasis(t_new);
    const CauchySystem next = Linearize(p, set, scale, R_new, t_new, B_new);
    if (!(next.cost < sys.cost)) return;
    const bool converged = sys.cost - next.cost < 1e-6 * sys.cost;
    *R = R_new;
    *t = t_new;
    B = B_new;
    sys = next;
    if (converged) return;
  }
}

// A model with its MSAC score.
struct ScoredModel {
  Eigen::Matrix3d E;
  MsacScore score;
};

// Local optimization of a sample's model: Gauss-Newton on its inliers, re-selected each round
// with a threshold that shrinks from lo_threshold_factor x threshold to the threshold. Returns the
// refined model where its MSAC cost is lower, else the model as given.
ScoredModel LocalOptimize(const ScoredModel& model, const NormalizedCorrespondences& p,
                          const LoRansacOptions& o) {
  // Any factorization: the Sampson error depends on E alone.
  const RelativePose start = DecomposeEssential(model.E)[0];
  Eigen::Matrix3d R = start.R;
  Eigen::Vector3d t = start.t;
  ScoredModel best = model;
  for (int round = 0; round < o.lo_rounds; ++round) {
    const double f = o.lo_rounds > 1 ? static_cast<double>(round) / (o.lo_rounds - 1) : 1.0;
    const double threshold =
        o.threshold_px * (o.lo_threshold_factor + f * (1.0 - o.lo_threshold_factor));
    const std::vector<int> set = InlierIndices(Skew(t) * R, p, threshold);
    if (set.size() < 6) break;  // 5 degrees of freedom: leave a residual to minimize
    GaussNewton(p, set, o.lo_steps, o.threshold_px, &R, &t);
    const Eigen::Matrix3d E_new = Skew(t) * R;
    const MsacScore score = Msac(E_new, p, o.threshold_px);
    if (score.cost < best.score.cost) best = {E_new, score};
  }
  return best;
}

// The order the sampler draws from: by score, best first, where the scores differ.
std::vector<int> DrawOrder(const std::vector<double>& score, size_t n, bool prosac, bool* ordered) {
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  *ordered = false;
  if (!prosac || score.size() != n) return order;
  const auto [lo, hi] = std::minmax_element(score.begin(), score.end());
  if (!(*hi > *lo)) return order;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return score[a] > score[b]; });
  *ordered = true;
  return order;
}

}  // namespace

LoRansacResult EstimateEssentialLoRansac(const NormalizedCorrespondences& matches,
                                         const LoRansacOptions& o) {
  o.Check();
  const Timer timer;
  LoRansacResult res;
  const int n = static_cast<int>(matches.size());
  if (n < 5) return res;
  const std::vector<int> order =
      DrawOrder(matches.score, matches.size(), o.prosac, &res.report.prosac);
  const NormalizedCorrespondences p = InDrawOrder(matches, order);
  // Without an ordering: uniform sampling.
  ProsacSampler sampler(n, 5, o.prosac_growth, o.seed, res.report.prosac);
  const double infinity = std::numeric_limits<double>::infinity();
  ScoredModel best{Eigen::Matrix3d::Zero(), {infinity, 0}};  // refined
  double best_minimal = infinity;  // the MSAC cost of the best model straight from a sample
  int needed = o.max_iterations;
  std::vector<int> sample;
  std::array<Eigen::Vector3d, 5> s0, s1;
  EssentialMatrices models;
  while (res.report.iterations < std::max(o.min_iterations, needed)) {
    sampler.Draw(&sample);
    ++res.report.iterations;
    for (int k = 0; k < 5; ++k) s0[k] = p.x0[sample[k]], s1[k] = p.x1[sample[k]];
    SolveEssentialFivePoint(s0, s1, &models);
    // The sample's best model under the bar: the best minimal cost, or the refined best.
    const double bar = o.optimize_against_minimal ? best_minimal : best.score.cost;
    std::optional<ScoredModel> candidate;
    for (const Eigen::Matrix3d& E : models) {
      // A model whose own sample cannot lie in front of both cameras is no possible motion.
      // Tested before the score: such models often score well, and a full score costs more.
      if (o.sample_cheirality && !PoseWithPointsInFront(E, s0, s1)) continue;
      ++res.report.models;
      const double bound = candidate ? candidate->score.cost : bar;
      const MsacScore score = Msac(E, p, o.threshold_px, bound);
      if (score.cost < bound) candidate = ScoredModel{E, score};
    }
    if (!candidate) continue;
    best_minimal = std::min(best_minimal, candidate->score.cost);
    ++res.report.local_optimizations;
    const ScoredModel refined = LocalOptimize(*candidate, p, o);
    if (!(refined.score.cost < best.score.cost)) continue;
    best = refined;
    needed = RansacIterationsNeeded(static_cast<double>(best.score.inliers) / n, 5, o.confidence,
                                    o.max_iterations);
    res.success = true;
  }
  if (res.success) {
    res.E = best.E;
    res.inlier_mask.assign(n, false);
    for (int i : InlierIndices(res.E, p, o.threshold_px)) res.inlier_mask[order[i]] = true;
    res.report.num_inliers = best.score.inliers;
    res.report.cost = best.score.cost;
  }
  res.report.ms = timer.ElapsedMs();
  return res;
}

LoRansacResult EstimateEssentialLoRansac(const Correspondences& matches, const Camera& camera0,
                                         const Camera& camera1, const LoRansacOptions& o) {
  return EstimateEssentialLoRansac(NormalizedCorrespondences::Of(matches, camera0, camera1), o);
}

}  // namespace uafusion
