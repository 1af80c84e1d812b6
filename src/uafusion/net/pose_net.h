// The "new" half (the paper's Fig. 3): a ResNet over the stacked images and a correspondence
// encoder, their features concatenated into two MLP branches. The pose branch predicts
// (tx, ty, tz), normalized to the unit t and turned into (alpha, beta) with the conventions of
// geometry/pose_parameterization.h, plus (yaw, pitch, roll); the uncertainty branch predicts the
// five log inverse variances, so that its range can meet the geometric ones (many decades).
#pragma once

#include <torch/torch.h>

#include "uafusion/eval/sigma_calibration.h"
#include "uafusion/net/net_config.h"
#include "uafusion/net/point_encoders.h"
#include "uafusion/net/resnet.h"

namespace uafusion {

// The solver's features the uncertainty branch reads with NetConfig::geometry_input: the five
// log lambda_g / 10 (0 where geometry failed), success, log(1 + inliers) / 5, the inlier share.
inline constexpr int kGeometryFeatures = 8;

// What the uncertainty branch also reads with PoseSolver::kWeightedEightPoint: log(1 + the sum of
// the weights) / 5 and log(the weighted mean squared Sampson distance under E) / 10.
inline constexpr int kEightPointFeatures = 2;

// What the pose branch reads of theta_g with NetConfig::pose_from_geometry: its unit t, its
// (yaw, pitch, roll) in radians, and 1 where it is used (geometry gave a pose and training does
// not hide it); forward motion and 0 elsewhere, so that the corrected branch stays finite.
inline constexpr int kGeometricPoseFeatures = 7;

struct PoseNetInput {
  torch::Tensor images;    // [B, 6, H, W] float, normalized; undefined without use_resnet
  torch::Tensor geometry;  // [B, kGeometryFeatures] float, with geometry_input; else undefined
  torch::Tensor geometric_pose;  // [B, kGeometricPoseFeatures], with pose_from_geometry
  torch::Tensor points;    // [B, N, C] float: K-normalized x0 y0 x1 y1 (and the inlier flag)
  torch::Tensor mask;      // [B, N] bool, true for a real correspondence
};

struct PoseNetOutput {
  torch::Tensor theta;       // [B, 5] (alpha, beta, yaw, pitch, roll), radians
  torch::Tensor log_lambda;  // [B, 5] log inverse variances, log(1/rad^2)
  torch::Tensor t;           // [B, 3] unit translation (from the vector, or from the angles)
  torch::Tensor attention;   // [B, N, N] of the last GNN layer, when asked for
  // PoseSolver::kWeightedEightPoint only (else undefined):
  torch::Tensor weight_logits;    // [B, N] each correspondence's logit; its weight is the sigmoid
  torch::Tensor essential;        // [B, 3, 3] float64 E of the weighted eight-point problem, unit
                                  // norm, differentiable in the logits (theta and t are not)
  torch::Tensor solver_features;  // [B, kEightPointFeatures], no gradient
  // PoseSolver::kBoth only: each head's own pose and log inverse variances, [B, 5] (theta and
  // log_lambda above are their fusion; the eight-point theta carries no gradient).
  torch::Tensor theta_regression, log_lambda_regression;
  torch::Tensor theta_eight_point, log_lambda_eight_point;
};

class PoseNetImpl : public torch::nn::Module {
 public:
  explicit PoseNetImpl(const NetConfig& config);
  PoseNetOutput forward(const PoseNetInput& input, bool want_attention = false);
  const NetConfig& config() const { return config_; }
  // The sigma scales `uafusion calibrate` fitted for this model, if any (saved in the model file).
  const std::optional<SigmaCalibration>& calibration() const { return calibration_; }
  void set_calibration(std::optional<SigmaCalibration> c) { calibration_ = std::move(c); }
  // The inference-time consistency gate (eval --gate, pose --gate override the model's).
  void set_gate(const FusionGateOptions& gate) {
    gate.Check();
    config_.gate = gate;
  }

 private:
  NetConfig config_;
  std::optional<SigmaCalibration> calibration_;
  ResNet resnet_{nullptr};
  AttentionGnn gnn_{nullptr};
  PointNet pointnet_{nullptr};
  torch::nn::Sequential pose_head_{nullptr}, uncertainty_head_{nullptr};
  torch::nn::Sequential weight_head_{nullptr};  // kWeightedEightPoint: a logit a correspondence
  torch::nn::Sequential correction_head_{nullptr};  // pose_from_geometry: the step from theta_g

  // The pose branch's theta (and t) from the pooled features f, by regression or by the weighted
  // eight-point head from the GNN's per-correspondence features.
  void RegressPose(const torch::Tensor& f, PoseNetOutput* out);
  // pose_from_geometry: where the input's geometric pose is used, out's pose becomes theta_g
  // moved by the correction head (t_g + dt, normalized; the Euler angles + d).
  void CorrectGeometricPose(const PoseNetInput& in, const torch::Tensor& f, PoseNetOutput* out);
  void SolveEightPoint(const PoseNetInput& in, const torch::Tensor& f,
                       const torch::Tensor& point_features, PoseNetOutput* out);
  // kBoth: out's regression pose and the eight-point theta_8, with the uncertainty branch's ten
  // log inverse variances (regression's, then the eight-point's), fused into out's pose.
  void FuseHeads(const torch::Tensor& theta_8, const torch::Tensor& log_lambda,
                 PoseNetOutput* out) const;
};
TORCH_MODULE(PoseNet);

// (alpha, beta) of unit vectors t [.., 3], differentiable: alpha = atan2(|(ty, tz)|, tx),
// beta = atan2(tz, ty) (the square root is guarded so the gradient stays finite at the poles).
torch::Tensor AlphaBetaFromUnitT(const torch::Tensor& t);
// The unit vector of (alpha, beta) [.., 2]: (cos a, sin a cos b, sin a sin b).
torch::Tensor UnitTFromAlphaBeta(const torch::Tensor& alpha_beta);

}  // namespace uafusion
