// Geometric uncertainty of the two-view BA optimum (the paper's Sec. 3.1).
//
// Lambda = J^T J over theta = (pose (5), X_1 .. X_n). The pose information is the Schur
// complement of the point blocks, S = sum_i A_i^T (I - B_i (B_i^T B_i)^-1 B_i^T) A_i, with
// A_i = d r_i / d pose (4x5) and B_i = d r_i / d X_i (4x3). Each point is eliminated on its own,
// so the cost is linear in n and no (5 + 3n)^2 matrix is ever formed. The covariance of the pose
// is S^-1 and each parameter's inverse variance (Eq. 3, J = every other parameter) is
// 1 / sigma_i^2 = 1 / (S^-1)_ii.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "uafusion/features/correspondences.h"
#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

enum class PointElimination {
  kQR,               // project A_i onto the left null space of B_i from a 4x3 Householder QR
  kNormalEquations,  // A^T A - A^T B (B^T B)^-1 B^T A: 1.4x cheaper, loses digits at low parallax
};
std::optional<PointElimination> PointEliminationFromString(const std::string& name);

struct PoseUncertaintyOptions {
  PointElimination elimination = PointElimination::kQR;  // how each point block is eliminated
  bool scale_by_residual_variance = true;  // divide Lambda by sigma^2 = RSS / (n - 5); false: the
                                           // paper's unit pixel noise
  double rank_tolerance = 1e-12;  // smallest / largest eigenvalue of the normalized S below this
                                  // marks a direction as unobservable
  double ill_conditioned = 1e6;   // condition number of S above which the pose is flagged
                                  // ill_conditioned (all five parameters are radians)
  double points_ill_conditioned = 1e12;  // estimated condition number of the full Lambda above
                                         // which points_ill_conditioned is set

  void Check() const;
};

struct PoseUncertainty {
  PoseMatrix information = PoseMatrix::Zero();        // S, the 5x5 reduced information, 1/rad^2
  PoseMatrix covariance = PoseMatrix::Zero();         // S^-1 (pseudo-inverse on the observable part
                                                      // if rank deficient)
  PoseVector inverse_variances = PoseVector::Zero();  // 1 / sigma_i^2 per parameter; 0 for an
                                                      // unobservable one
  double residual_variance = 1.0;        // sigma^2 of one residual in pixels^2 (1 when not scaled)
  int dof = 0;                           // 4n - 5 - 3n = n - 5
  double condition_number = 0.0;         // of S, largest / smallest eigenvalue
  bool ill_conditioned = false;          // condition_number > options.ill_conditioned: some pose
                                         // direction (usually the translation) is barely observable
  double full_condition_estimate = 0.0;  // of the whole Lambda, from S and each point's 3x3
                                         // block (within a factor of ~10)
  bool points_ill_conditioned = false;   // some point's depth is barely observable (near the
                                         // epipole or at infinity); a dense inverse of Lambda
                                         // (ceres::Covariance) loses most digits there, the
                                         // per-point QR does not
  bool rank_deficient = false;           // some direction of the pose is not observable
  bool valid = false;                    // false: fewer than 6 points or non-finite input
};

// theta and points at the BA optimum, one point per correspondence.
PoseUncertainty ComputePoseUncertainty(const Correspondences& matches, const Camera& camera0,
                                       const Camera& camera1, const PoseVector& theta,
                                       const std::vector<Eigen::Vector3d>& points,
                                       const PoseUncertaintyOptions& options);

}  // namespace uafusion
