#include "uafusion/train/ablation.h"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>

#include "uafusion/eval/pose_metrics.h"
#include "uafusion/net/model_io.h"
#include "uafusion/util/atomic_file.h"
#include "uafusion/util/statistics.h"

namespace uafusion {

namespace fs = std::filesystem;

std::vector<AblationVariant> Table3Variants() {
  return {
      {"DNN-Fusion (ours)", "ours", [](NetConfig&) {}},
      {"Aleatoric Uncertainty", "aleatoric",
       [](NetConfig& c) { c.uncertainty = UncertaintyMode::kAleatoric; }},
      {"w/o Uncertainty", "no_uncertainty",
       [](NetConfig& c) { c.uncertainty = UncertaintyMode::kNone; }},
      {"Median Uncertainty", "median",
       [](NetConfig& c) { c.uncertainty = UncertaintyMode::kMedian; }},
      {"w/o Attention", "no_attention",
       [](NetConfig& c) { c.point_encoder = PointEncoder::kMeanGnn; }},
      {"Discontinuity", "discontinuity",
       [](NetConfig& c) { c.translation = TranslationOutput::kAngles; }},
      {"w/o ResNet", "no_resnet", [](NetConfig& c) { c.use_resnet = false; }},
      {"w/o GNN", "no_gnn", [](NetConfig& c) { c.point_encoder = PointEncoder::kNone; }},
      {"PointNet", "pointnet", [](NetConfig& c) { c.point_encoder = PointEncoder::kPointNet; }},
      // Beyond the paper: the solver's statistics as inputs of the uncertainty branch.
      {"Geometry-aware uncertainty", "geometry_input",
       [](NetConfig& c) { c.geometry_input = true; }},
      // Beyond the paper: the pose branch corrects theta_g where geometry gave a pose.
      {"Pose corrected from geometry", "pose_from_geometry",
       [](NetConfig& c) { c.pose_from_geometry = true; }},
      // Beyond the paper: the consistency gate (fusion/fusion_gate.h), ours is "pair".
      {"Plain Bayes fusion (no gate)", "no_gate",
       [](NetConfig& c) { c.gate.mode = FusionGate::kNone; }, true},
      {"Per-parameter gate", "parameter_gate",
       [](NetConfig& c) { c.gate.mode = FusionGate::kParameter; }, true},
  };
}

namespace {

nlohmann::json ToJson(const AblationResult& r) {
  return {{"name", r.name},
          {"key", r.key},
          {"t_mean", r.t_mean},
          {"t_median", r.t_median},
          {"R_mean", r.R_mean},
          {"R_median", r.R_median},
          {"t_mean_dnn", r.t_mean_dnn},
          {"R_mean_dnn", r.R_mean_dnn},
          {"pairs", r.pairs}};
}

AblationResult FromJson(const nlohmann::json& j) {
  AblationResult r;
  r.name = j.at("name");
  r.key = j.at("key");
  r.t_mean = j.at("t_mean");
  r.t_median = j.at("t_median");
  r.R_mean = j.at("R_mean");
  r.R_median = j.at("R_median");
  r.t_mean_dnn = j.at("t_mean_dnn");
  r.R_mean_dnn = j.at("R_mean_dnn");
  r.pairs = j.at("pairs");
  return r;
}

// The variant's row of the table. An empty test cache has means of 0, as this table always had
// (util's Mean is NaN there); its medians are NaN.
AblationResult Summarize(const AblationVariant& v, const CacheEvaluation& ev) {
  auto mean = [](const std::vector<double>& x) { return x.empty() ? 0.0 : Mean(x); };
  AblationResult r;
  r.name = v.name;
  r.key = v.key;
  r.t_mean = mean(ev.output.err_t);
  r.t_median = Median(ev.output.err_t);
  r.R_mean = mean(ev.output.err_R);
  r.R_median = Median(ev.output.err_R);
  r.t_mean_dnn = mean(ev.network.err_t);
  r.R_mean_dnn = mean(ev.network.err_R);
  r.pairs = static_cast<int>(ev.output.err_t.size());
  return r;
}

// The variant's trained model: trained (or resumed) in OUT/<key>, or, for an inference-only
// variant, ours' model (trained first when it is not there) with the variant's config.
std::optional<PoseNet> VariantModel(const TrainOptions& base, const AblationVariant& v,
                                    const TrainProgress& progress, std::string* error) {
  TrainOptions o = base;
  o.out_dir = (fs::path(base.out_dir) / (v.inference_only ? "ours" : v.key)).string();
  if (!v.inference_only) v.edit(o.net);
  o.resume = fs::exists(fs::path(o.out_dir) / "checkpoint.pt");
  const fs::path model = fs::path(o.out_dir) / "model.pt";
  std::string path = model.string();
  if (!v.inference_only || !fs::exists(model)) {
    const auto trained = Train(o, progress, error);
    if (!trained) return std::nullopt;
    path = trained->model_path;
  }
  auto net = LoadModel(path, error);
  if (!net) return std::nullopt;
  if (v.inference_only) {
    NetConfig c = (*net)->config();
    v.edit(c);
    (*net)->set_gate(c.gate);  // the only inference-time part of the config
  }
  return net;
}

}  // namespace

std::optional<std::vector<AblationResult>> RunAblation(
    const TrainOptions& base, const std::string& test_cache, const std::vector<std::string>& only,
    const std::function<void(int, int, int, int, int, double)>& progress, std::string* error) {
  std::vector<AblationVariant> variants;
  for (const AblationVariant& v : Table3Variants())
    if (only.empty() || std::find(only.begin(), only.end(), v.key) != only.end())
      variants.push_back(v);
  if (variants.empty()) {
    *error = "no such ablation variant";
    return std::nullopt;
  }
  std::vector<AblationResult> out;
  for (size_t k = 0; k < variants.size(); ++k) {
    const AblationVariant& v = variants[k];
    const fs::path dir = fs::path(base.out_dir) / v.key;
    const fs::path done = dir / "result.json";
    if (fs::exists(done)) {
      try {
        std::ifstream in(done);
        out.push_back(FromJson(nlohmann::json::parse(in)));
        continue;
      } catch (const std::exception&) {
        // A damaged result: train and evaluate again.
      }
    }
    auto net = VariantModel(
        base, v,
        [&](int epoch, int batch, int batches, double loss) {
          if (progress)
            progress(static_cast<int>(k), static_cast<int>(variants.size()), epoch, batch, batches,
                     loss);
        },
        error);
    if (!net) return std::nullopt;
    fs::create_directories(dir);
    const auto ev = EvaluateOnCache(*net, test_cache, base.batch_size, error);
    if (!ev) return std::nullopt;
    const AblationResult r = Summarize(v, *ev);
    if (!WriteStringAtomically(done.string(), "the variant's result", ToJson(r).dump(2) + "\n",
                               error))
      return std::nullopt;
    out.push_back(r);
  }
  return out;
}

std::string AblationTableMarkdown(const std::vector<AblationResult>& rows) {
  std::string s =
      "| variant | pairs | t mean | t median | R mean | R median | DNN t mean | DNN R mean |\n"
      "|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const AblationResult& r : rows)
    s += fmt::format("| {} | {} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} |\n", r.name,
                     r.pairs, r.t_mean, r.t_median, r.R_mean, r.R_median, r.t_mean_dnn,
                     r.R_mean_dnn);
  return s;
}

std::string AblationTableCsv(const std::vector<AblationResult>& rows) {
  std::string s = "variant,key,pairs,t_mean,t_median,R_mean,R_median,t_mean_dnn,R_mean_dnn\n";
  for (const AblationResult& r : rows)
    s += fmt::format("\"{}\",{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n", r.name, r.key,
                     r.pairs, r.t_mean, r.t_median, r.R_mean, r.R_median, r.t_mean_dnn,
                     r.R_mean_dnn);
  return s;
}

}  // namespace uafusion
