#include "uafusion/net/model_io.h"

#include <filesystem>
#include <map>

#include "uafusion/util/atomic_file.h"

namespace uafusion {

bool SaveModel(PoseNet& net, const std::string& path, std::string* error) {
  auto write = [&](const std::string& tmp, std::string*) {
    torch::serialize::OutputArchive archive;
    net->save(archive);
    archive.write("uafusion_config", c10::IValue(ToJson(net->config()).dump()));
    if (net->calibration())  // absent otherwise, so an uncalibrated model's bytes do not change
      archive.write("uafusion_calibration", c10::IValue(ToJson(*net->calibration()).dump()));
    archive.save_to(tmp);
    return true;
  };
  return WriteFileAtomically(path, "the model", write, error);
}

std::optional<PoseNet> LoadModel(const std::string& path, std::string* error) {
  if (!std::filesystem::exists(path)) {
    *error = "model file not found: " + path;
    return std::nullopt;
  }
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path);
  } catch (const std::exception&) {
    *error = path + ": not a LibTorch archive (is it a uafusion model?)";
    return std::nullopt;
  }
  c10::IValue config_value;
  if (!archive.try_read("uafusion_config", config_value) || !config_value.isString()) {
    *error = path + ": no uafusion_config in the archive (not a uafusion model)";
    return std::nullopt;
  }
  NetConfig config;
  try {
    config = NetConfigFromJson(nlohmann::json::parse(config_value.toStringRef()));
  } catch (const std::exception& e) {
    *error = path + ": " + e.what();
    return std::nullopt;
  }
  PoseNet net(config);
  // Module::load resizes tensors to whatever the archive holds, so the shapes are checked here.
  std::map<std::string, std::vector<int64_t>> shapes;
  for (const auto& p : net->named_parameters()) shapes[p.key()] = p.value().sizes().vec();
  for (const auto& b : net->named_buffers()) shapes[b.key()] = b.value().sizes().vec();
  try {
    net->load(archive);
  } catch (const std::exception& e) {
    *error = path + ": parameters do not fit the model's config (" +
             std::string(e.what()).substr(0, 160) + ")";
    return std::nullopt;
  }
  for (const auto& p : net->named_parameters())
    if (p.value().sizes().vec() != shapes[p.key()]) {
      *error = path + ": parameters do not fit the model's config (" + p.key() + ")";
      return std::nullopt;
    }
  c10::IValue calibration_value;
  if (archive.try_read("uafusion_calibration", calibration_value)) {
    try {
      net->set_calibration(
          SigmaCalibrationFromJson(nlohmann::json::parse(calibration_value.toStringRef())));
    } catch (const std::exception& e) {
      *error = path + ": bad sigma calibration (" + std::string(e.what()).substr(0, 160) + ")";
      return std::nullopt;
    }
  }
  net->eval();
  return net;
}

}  // namespace uafusion
