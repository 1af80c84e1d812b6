#include "uafusion/net/net_config.h"

#include <cmath>
#include <stdexcept>

#include "uafusion/util/json_number.h"

namespace uafusion {

std::string ToString(PointEncoder v) { return EnumToString(kPointEncoderNames, v); }
std::string ToString(UncertaintyMode v) { return EnumToString(kUncertaintyModeNames, v); }
std::string ToString(TranslationOutput v) { return EnumToString(kTranslationOutputNames, v); }
std::string ToString(PoseSolver v) { return EnumToString(kPoseSolverNames, v); }

namespace {

// The enum of a config field from its name; the message lists the accepted names.
template <typename E, size_t N>
E EnumFrom(const std::string& field, const std::string& s, const EnumTable<E, N>& table) {
  if (const auto e = EnumFromString(table, s)) return *e;
  throw std::invalid_argument("config field " + field + ": '" + s + "' is not one of " +
                              EnumNames(table));
}

}  // namespace

void NetConfig::Check() const {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("NetConfig: " + what);
  };
  need(version == kNetConfigVersion, "version differs from this build's");
  // Upper bounds too: a config comes from a file, and one that asks for a network or an input
  // beyond any real use would exhaust memory instead of being refused.
  need(image_width >= 32 && image_height >= 32 && image_width <= 4096 && image_height <= 4096,
       "image_width/height in [32, 4096]");
  need(resnet_depth == 18 || resnet_depth == 34, "resnet_depth is 18 or 34");
  need(resnet_width >= 4 && resnet_width <= 128, "resnet_width in [4, 128]");
  need(gnn_dim >= 8 && gnn_dim <= 1024, "gnn_dim in [8, 1024]");
  need(gnn_layers >= 1 && gnn_layers <= 12, "gnn_layers in [1, 12]");
  need(max_points >= 8 && max_points <= 65536, "max_points in [8, 65536]");
  need(head_hidden >= 8 && head_hidden <= 8192, "head_hidden in [8, 8192]");
  need(use_resnet || point_encoder != PointEncoder::kNone,
       "the network needs an image or a point "
       "branch");
  for (double s : image_std) need(s > 0 && std::isfinite(s), "image_std finite and > 0");
  for (double m : image_mean) need(std::isfinite(m), "image_mean finite");
  for (double l : median_log_lambda) need(std::isfinite(l), "median_log_lambda finite");
  need(!eight_point_head() || point_encoder == PointEncoder::kAttentionGnn ||
           point_encoder == PointEncoder::kMeanGnn,
       "pose_solver " + ToString(pose_solver) + " needs point_encoder attention_gnn or mean_gnn");
  need(inlier_dropout >= 0.0 && inlier_dropout <= 1.0, "inlier_dropout in [0, 1]");
  need(inlier_threshold > 0.0 && inlier_threshold < 1.0, "inlier_threshold in (0, 1)");
  need(essential_loss_weight >= 0.0 && essential_loss_weight <= 1e3,
       "essential_loss_weight in [0, 1000]");
  need(gate.probability > 0.0 && gate.probability < 1.0, "gate_probability in (0, 1)");
  need(!pose_from_geometry ||
           (pose_solver == PoseSolver::kRegression && translation == TranslationOutput::kVector),
       "pose_from_geometry needs pose_solver regression and translation vector");
}

nlohmann::json ToJson(const NetConfig& c) {
  nlohmann::json j = {{"version", c.version},
                      {"image_width", c.image_width},
                      {"image_height", c.image_height},
                      {"use_resnet", c.use_resnet},
                      {"resnet_depth", c.resnet_depth},
                      {"resnet_width", c.resnet_width},
                      {"point_encoder", ToString(c.point_encoder)},
                      {"gnn_dim", c.gnn_dim},
                      {"gnn_layers", c.gnn_layers},
                      {"inlier_input", c.inlier_input},
                      {"max_points", c.max_points},
                      {"head_hidden", c.head_hidden},
                      {"geometry_input", c.geometry_input},
                      {"uncertainty", ToString(c.uncertainty)},
                      {"translation", ToString(c.translation)},
                      {"median_log_lambda", c.median_log_lambda},
                      {"image_mean", c.image_mean},
                      {"image_std", c.image_std},
                      {"gate", ToString(c.gate.mode)},
                      {"gate_probability", c.gate.probability}};
  // The fields added since the shipped model only where they are used, so that its file (and the
  // recipe that rebuilds it byte for byte) is what it was before they existed.
  if (c.inlier_dropout != 0.0) j["inlier_dropout"] = c.inlier_dropout;
  if (c.gate.choose_minimum) j["choose_geometric_minimum"] = true;
  // Written only where it is not the default, so that models saved before it existed keep their
  // config (and their checksum) and get the default.
  if (!c.gate.own_minimum_sigma) j["own_minimum_sigma"] = false;
  if (c.pose_from_geometry) j["pose_from_geometry"] = true;
  if (c.pose_solver != PoseSolver::kRegression) {
    j["pose_solver"] = ToString(c.pose_solver);
    j["inlier_threshold"] = c.inlier_threshold;
    j["essential_loss_weight"] = c.essential_loss_weight;
  }
  return j;
}

NetConfig NetConfigFromJson(const nlohmann::json& j, const NetConfig& base) {
  if (!j.is_object()) throw std::invalid_argument("network config must be a JSON object");
  NetConfig c = base;
  for (const auto& [key, value] : j.items()) {
    try {
      if (key == "version")
        c.version = JsonInteger<int>(value, key);
      else if (key == "image_width")
        c.image_width = JsonInteger<int>(value, key);
      else if (key == "image_height")
        c.image_height = JsonInteger<int>(value, key);
      else if (key == "use_resnet")
        c.use_resnet = value.get<bool>();
      else if (key == "resnet_depth")
        c.resnet_depth = JsonInteger<int>(value, key);
      else if (key == "resnet_width")
        c.resnet_width = JsonInteger<int>(value, key);
      else if (key == "point_encoder")
        c.point_encoder = EnumFrom(key, value.get<std::string>(), kPointEncoderNames);
      else if (key == "gnn_dim")
        c.gnn_dim = JsonInteger<int>(value, key);
      else if (key == "gnn_layers")
        c.gnn_layers = JsonInteger<int>(value, key);
      else if (key == "inlier_input")
        c.inlier_input = value.get<bool>();
      else if (key == "max_points")
        c.max_points = JsonInteger<int>(value, key);
      else if (key == "head_hidden")
        c.head_hidden = JsonInteger<int>(value, key);
      else if (key == "geometry_input")
        c.geometry_input = value.get<bool>();
      else if (key == "pose_from_geometry")
        c.pose_from_geometry = value.get<bool>();
      else if (key == "uncertainty")
        c.uncertainty = EnumFrom(key, value.get<std::string>(), kUncertaintyModeNames);
      else if (key == "translation")
        c.translation = EnumFrom(key, value.get<std::string>(), kTranslationOutputNames);
      else if (key == "inlier_dropout")
        c.inlier_dropout = value.get<double>();
      else if (key == "pose_solver")
        c.pose_solver = EnumFrom(key, value.get<std::string>(), kPoseSolverNames);
      else if (key == "inlier_threshold")
        c.inlier_threshold = value.get<double>();
      else if (key == "essential_loss_weight")
        c.essential_loss_weight = value.get<double>();
      else if (key == "median_log_lambda")
        c.median_log_lambda = value.get<std::array<double, 5>>();
      else if (key == "image_mean")
        c.image_mean = value.get<std::array<double, 3>>();
      else if (key == "image_std")
        c.image_std = value.get<std::array<double, 3>>();
      else if (key == "gate")
        c.gate.mode = EnumFrom(key, value.get<std::string>(), kFusionGateNames);
      else if (key == "gate_probability")
        c.gate.probability = value.get<double>();
      else if (key == "choose_geometric_minimum")
        c.gate.choose_minimum = value.get<bool>();
      else if (key == "own_minimum_sigma")
        c.gate.own_minimum_sigma = value.get<bool>();
      else
        throw std::invalid_argument("unknown network config field '" + key + "'");
    } catch (const nlohmann::json::exception& e) {
      throw std::invalid_argument("network config field '" + key + "': " + e.what());
    }
  }
  if (c.version != kNetConfigVersion)
    throw std::invalid_argument("network config version " + std::to_string(c.version) +
                                ", this build reads version " + std::to_string(kNetConfigVersion));
  c.Check();
  return c;
}

}  // namespace uafusion
