// The network's geometric pose head (beyond the paper; NetConfig::pose_solver): the GNN weighs
// each correspondence, and a weighted eight-point problem turns the weights into an essential
// matrix in closed form, the eigenvector of A^T W A of least eigenvalue (Yi et al., "Learning to
// Find Good Correspondences", CVPR 2018). The matrix is then decomposed into its four poses and
// the one with the most weight in front of both cameras is taken.
//
// Points are K-normalized rows x0 y0 x1 y1 (further channels are ignored), the epipolar
// constraint is x1^T E x0 = 0 with E = [t]x R of cam1_from_cam0 (geometry/pose_parameterization.h).
// Everything runs in float64: the 9x9 system of K-normalized coordinates is badly conditioned in
// float32 for narrow fields of view.
#pragma once

#include <torch/torch.h>

namespace uafusion {

// points [B, N, >=4], weights [B, N] >= 0, mask [B, N] bool (true: a real correspondence) ->
// E [B, 3, 3] float64, unit Frobenius norm, sign arbitrary. Differentiable in the weights. Each
// image's points are first moved to zero mean and mean distance sqrt(2) (Hartley), with statistics
// of the masked points that carry no gradient. A pair with fewer than eight points gives a finite
// but meaningless E. (Reweighting by the Sampson gradient, to minimize the geometric instead of
// the algebraic error, was tried: with the true inliers as weights it raised the mean translation
// error on 51 generated validation samples from 17.8 to 19.3 degrees, so it is not used.)
torch::Tensor WeightedEightPoint(const torch::Tensor& points, const torch::Tensor& weights,
                                 const torch::Tensor& mask);

struct EssentialPose {
  torch::Tensor R;  // [B, 3, 3] float64, rotation of cam1_from_cam0
  torch::Tensor t;  // [B, 3] float64, unit translation of cam1_from_cam0
};

// The pose of E [B, 3, 3] among its four decompositions whose triangulated correspondences have
// the largest total weight in front of both cameras. Carries no gradient.
EssentialPose DecomposeEssential(const torch::Tensor& E, const torch::Tensor& points,
                                 const torch::Tensor& weights);

// theta = (alpha, beta, yaw, pitch, roll) of R [B, 3, 3] and unit t [B, 3], the inverse of
// PoseFromTheta in geometry/pose_parameterization.h. Differentiable.
torch::Tensor ThetaFromRotationTranslation(const torch::Tensor& R, const torch::Tensor& t);

// E = [t]x R of theta [B, 5], float64, unit Frobenius norm.
torch::Tensor EssentialFromTheta(const torch::Tensor& theta);

// The squared Sampson distance [B, N] of each correspondence of points [B, N, >=4] under
// E [B, 3, 3], in K-normalized units squared.
torch::Tensor SampsonSquared(const torch::Tensor& E, const torch::Tensor& points);

// The true inliers [B, N] (1 or 0, float64, no gradient): a Sampson distance under the essential
// matrix of theta_gt [B, 5] below threshold (K-normalized units). The eight-point head's labels.
torch::Tensor TrueInliers(const torch::Tensor& theta_gt, const torch::Tensor& points,
                          double threshold);

}  // namespace uafusion
