// The network's configuration: architecture, input sizes and the Table 3 ablation switches. Plain
// data (no LibTorch), so it travels as JSON inside every model file and checkpoint, and a model
// loads with no other file.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>

#include "uafusion/fusion/fusion_gate_options.h"
#include "uafusion/util/enum_strings.h"

namespace uafusion {

// Bumped when a model file's layout changes; a file of another version is refused with a message.
inline constexpr int kNetConfigVersion = 1;

enum class PointEncoder {
  kAttentionGnn,  // the paper's self-attention GNN (Eq. 6-7)
  kMeanGnn,       // ablation "w/o Attention": messages are the plain mean of the values
  kPointNet,      // ablation "PointNet": shared MLP + max pooling
  kNone,          // ablation "w/o GNN"
};
enum class UncertaintyMode {
  kFused,      // ours: learned lambda_d, loss on the fused pose (Eq. 10)
  kAleatoric,  // ablation: Gaussian NLL on the DNN alone, fused only at inference
  kMedian,     // ablation: lambda_d fixed to the training set's median lambda_g, loss on the fusion
  kNone,       // ablation "w/o Uncertainty": regression of the DNN pose, no fusion
};
// How the network's pose branch produces theta_d.
enum class PoseSolver {
  kRegression,          // the paper: an MLP on the pooled features regresses the pose
  kWeightedEightPoint,  // beyond the paper: the GNN weighs each correspondence, a weighted
                        // eight-point problem gives E in closed form (net/weighted_eight_point.h)
  kBoth,  // beyond the paper: both heads, each with its own sigma, fused per parameter (circular
          // Bayes, as with geometry), so a fit with little support falls back to the regression
};
enum class TranslationOutput {
  kVector,  // predict (tx, ty, tz), normalize, convert to (alpha, beta): continuous
  kAngles,  // ablation "Discontinuity": predict (alpha, beta) directly
};

// The names in config files and model files.
inline constexpr EnumTable<PointEncoder, 4> kPointEncoderNames = {
    {{PointEncoder::kAttentionGnn, "attention_gnn"},
     {PointEncoder::kMeanGnn, "mean_gnn"},
     {PointEncoder::kPointNet, "pointnet"},
     {PointEncoder::kNone, "none"}}};
inline constexpr EnumTable<UncertaintyMode, 4> kUncertaintyModeNames = {
    {{UncertaintyMode::kFused, "fused"},
     {UncertaintyMode::kAleatoric, "aleatoric"},
     {UncertaintyMode::kMedian, "median"},
     {UncertaintyMode::kNone, "none"}}};
inline constexpr EnumTable<PoseSolver, 3> kPoseSolverNames = {
    {{PoseSolver::kRegression, "regression"},
     {PoseSolver::kWeightedEightPoint, "weighted_eight_point"},
     {PoseSolver::kBoth, "regression_and_eight_point"}}};
inline constexpr EnumTable<TranslationOutput, 2> kTranslationOutputNames = {
    {{TranslationOutput::kVector, "vector"}, {TranslationOutput::kAngles, "angles"}}};

std::string ToString(PointEncoder v);
std::string ToString(UncertaintyMode v);
std::string ToString(TranslationOutput v);
std::string ToString(PoseSolver v);

struct NetConfig {
  int version = kNetConfigVersion;
  int image_width = 128;   // network input width (the paper: 256)
  int image_height = 96;   // network input height (the paper: 192)
  bool use_resnet = true;  // false: ablation "w/o ResNet"
  int resnet_depth = 18;   // 18 or 34 (BasicBlock stages 2-2-2-2 or 3-4-6-3)
  int resnet_width = 16;   // channels of the first stage (64 in the standard ResNet)
  PointEncoder point_encoder = PointEncoder::kAttentionGnn;
  int gnn_dim = 128;            // feature size d of the GNN (the paper: 128)
  int gnn_layers = 4;           // message-passing layers (the paper: 4)
  bool inlier_input = true;     // add the geometric inlier flag to each correspondence (n x 5)
  int max_points = 256;         // correspondences per pair fed to the GNN (a subset when more)
  double inlier_dropout = 0.0;  // training only: the share of pairs shown as if geometry had
                                // failed (inlier flags and geometry_input features zeroed), so
                                // that the network also learns to weigh matches on its own
  int head_hidden = 256;        // hidden width of the pose and uncertainty MLPs
  bool geometry_input = false;  // beyond the paper: the uncertainty branch also reads the solver's
                                // log lambda_g, success and inlier statistics (PoseNetInput)
  bool pose_from_geometry = false;  // beyond the paper: where geometry gave a pose, the pose branch
                                    // corrects theta_g (a learned step, zero at initialization)
                                    // instead of regressing a pose from nothing; else regression
  UncertaintyMode uncertainty = UncertaintyMode::kFused;
  TranslationOutput translation = TranslationOutput::kVector;
  PoseSolver pose_solver = PoseSolver::kRegression;  // the eight-point heads need a GNN encoder
  double inlier_threshold = 5e-3;  // kWeightedEightPoint's training label: a correspondence fits
                                   // the true pose when its Sampson distance in K-normalized
                                   // units is below this (5e-3: 2.5 px at f = 500 px)
  double essential_loss_weight = 0.5;  // kWeightedEightPoint: weight of the essential-matrix loss
                                       // beside the weights' cross-entropy (pose_loss.h)
  std::array<double, 5> median_log_lambda{};  // kMedian: log of the training set's median lambda_g
  std::array<double, 3> image_mean{0.45, 0.45, 0.45};  // RGB in [0, 1], subtracted
  std::array<double, 3> image_std{0.25, 0.25, 0.25};   // and divided by
  FusionGateOptions gate;  // inference: reject a network inconsistent with geometry (fusion_gate.h)

  int point_channels() const { return inlier_input ? 5 : 4; }
  bool regression_head() const { return pose_solver != PoseSolver::kWeightedEightPoint; }
  bool eight_point_head() const { return pose_solver != PoseSolver::kRegression; }
  // The network's output depends on theta_g or lambda_g, so it runs again for another minimum.
  bool reads_geometry() const { return geometry_input || pose_from_geometry; }
  void Check() const;  // throws std::invalid_argument
};

nlohmann::json ToJson(const NetConfig& c);
// Throws std::invalid_argument naming the field on a bad or missing value, and on a version other
// than kNetConfigVersion. Fields absent from j keep `base`'s values (config files override).
NetConfig NetConfigFromJson(const nlohmann::json& j, const NetConfig& base = NetConfig());

}  // namespace uafusion
