#include "uafusion/uncertainty/information_inverse.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>

namespace uafusion {

namespace {

// cond(S), and an estimate of cond(Lambda): its spectrum spans at least that of S and of every
// point block (scaled like S).
void SetConditioning(const PoseMatrix& S, double point_min, double point_max, double scale,
                     const PoseUncertaintyOptions& options, PoseUncertainty* out) {
  const Eigen::SelfAdjointEigenSolver<PoseMatrix> raw(S, Eigen::EigenvaluesOnly);
  const double smin = raw.eigenvalues()[0], smax = raw.eigenvalues()[kNumPoseParams - 1];
  constexpr double kHuge = std::numeric_limits<double>::max();
  out->condition_number = smin > 0.0 ? smax / smin : kHuge;
  out->ill_conditioned = out->condition_number > options.ill_conditioned;
  const double full_max = std::max(smax, scale * point_max);
  const double full_min = std::min(smin, scale * point_min);
  out->full_condition_estimate = full_min > 0.0 ? full_max / full_min : kHuge;
  out->points_ill_conditioned = out->full_condition_estimate > options.points_ill_conditioned;
}

// The covariance as the pseudo-inverse of S over its observable eigen-directions (S scaled to
// unit diagonal first, so that the rank test does not depend on units), and the inverse
// variances, 0 for a parameter that moves along an unobservable direction.
void InvertOnObservableDirections(const PoseMatrix& S, const PoseUncertaintyOptions& options,
                                  PoseUncertainty* out) {
  const PoseVector d = S.diagonal();
  if ((d.array() <= 0.0).any()) out->rank_deficient = true;
  const PoseVector dinv = d.array().max(1e-300).sqrt().inverse();
  const PoseMatrix N = dinv.asDiagonal() * S * dinv.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<PoseMatrix> eig(N);
  const PoseVector ev = eig.eigenvalues();
  const double emax = ev.maxCoeff();
  PoseMatrix Ninv = PoseMatrix::Zero();
  PoseMatrix null_proj = PoseMatrix::Zero();
  for (int k = 0; k < kNumPoseParams; ++k) {
    const auto v = eig.eigenvectors().col(k);
    if (ev[k] > options.rank_tolerance * emax) {
      Ninv.noalias() += v * v.transpose() / ev[k];
    } else {
      out->rank_deficient = true;
      null_proj.noalias() += v * v.transpose();
    }
  }
  out->covariance = dinv.asDiagonal() * Ninv * dinv.asDiagonal();
  for (int i = 0; i < kNumPoseParams; ++i) {
    const bool unobservable = null_proj(i, i) > 1e-6 || d[i] <= 0.0;
    out->inverse_variances[i] = unobservable ? 0.0 : 1.0 / out->covariance(i, i);
  }
}

}  // namespace

void FinishPoseUncertainty(PoseMatrix S, double rss, double point_min, double point_max,
                           const PoseUncertaintyOptions& options, PoseUncertainty* out) {
  out->valid = false;
  if (!S.allFinite() || out->dof <= 0) return;
  S = 0.5 * (S + S.transpose());
  if (options.scale_by_residual_variance) {
    out->residual_variance = rss / out->dof;
    if (!(out->residual_variance > 0.0)) return;  // an exact fit carries no noise estimate
    S /= out->residual_variance;
  }
  out->information = S;
  const double scale = options.scale_by_residual_variance ? 1.0 / out->residual_variance : 1.0;
  SetConditioning(S, point_min, point_max, scale, options, out);
  InvertOnObservableDirections(S, options, out);
  out->valid = out->covariance.allFinite() && out->inverse_variances.allFinite();
}

}  // namespace uafusion
