#include "network_flags.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "commands.h"
#include "uafusion/io/result_json.h"

namespace uafusion::cli {

namespace fs = std::filesystem;

std::string DefaultModelPath() {
  if (const char* env = std::getenv("UAFUSION_MODEL"); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    for (const fs::path& dir : {exe.parent_path(), exe.parent_path().parent_path()}) {
      const fs::path p = dir / "models" / "uafusion_default.pt";
      if (fs::exists(p)) return p.string();
    }
  return "models/uafusion_default.pt";
}

#ifdef UAFUSION_WITH_TORCH

PoseNet LoadNetworkOrThrow(const std::string& path) {
  std::string err;
  auto net = LoadModel(path.empty() ? DefaultModelPath() : path, &err);
  if (!net) throw CommandError(err);
  return *net;
}

nlohmann::json NetworkEstimateToJson(const ImagePairResult& r, const NetworkEstimate& e) {
  const GeometricPoseResult& g = r.geometric;
  const bool ok = g.ok();
  nlohmann::json j;
  j["status"] = "success";
  j["geometric_status"] = ToString(g.status);
  j["inliers"] = g.num_inliers;
  j["matches"] = g.num_matches;
  j["theta_g"] = PoseVectorToJson(ok ? g.theta : PoseVector::Zero());
  j["lambda_g"] = PoseVectorToJson(ok ? g.uncertainty.inverse_variances : PoseVector::Zero());
  j["theta_d"] = PoseVectorToJson(e.theta_d);
  j["lambda_d"] = PoseVectorToJson(e.lambda_d);
  j["theta_f"] = PoseVectorToJson(e.theta_f);
  j["lambda_f"] = PoseVectorToJson(e.lambda_f);
  j["weight_g"] = PoseVectorToJson(e.weight_g);
  const RelativePose f = PoseFromTheta(e.theta_f);
  j["R"] = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) j["R"].push_back({f.R(r, 0), f.R(r, 1), f.R(r, 2)});
  j["t"] = {f.t.x(), f.t.y(), f.t.z()};
  j["covariance_f"] = nlohmann::json::array();
  for (int r = 0; r < 5; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 5; ++c)
      row.push_back(r == c && e.lambda_f[r] > 0 ? 1.0 / e.lambda_f[r] : 0.0);
    j["covariance_f"].push_back(row);
  }
  j["timings_ms"] = {{"match", r.match_ms}, {"geometric", g.timings.total_ms()}, {"network", e.ms}};
  j["time_ms"] = r.match_ms + g.timings.total_ms() + e.ms;
  return j;
}

#endif

}  // namespace uafusion::cli
