#include "uafusion/net/model_io.h"

#include <filesystem>
#include <map>
#include <sstream>

#include "uafusion/util/atomic_file.h"
#include "uafusion/util/sha256.h"
#include "uafusion/util/zip_archive_check.h"

namespace uafusion {

namespace {

std::string ModelDigest(PoseNet& net, const std::string& config, const std::string& calibration) {
  return NetworkDigest(net, {config, calibration});
}

std::string CalibrationJson(PoseNet& net) {
  return net->calibration() ? ToJson(*net->calibration()).dump() : std::string();
}

}  // namespace

std::string NetworkDigest(PoseNet& net, const std::vector<std::string>& texts) {
  Sha256 h;
  for (const std::string& t : texts) {
    const uint64_t n = t.size();  // the length first, so that the split of the texts counts
    h.Update(&n, sizeof n);
    h.Update(t);
  }
  std::map<std::string, torch::Tensor> tensors;
  for (const auto& p : net->named_parameters()) tensors[p.key()] = p.value();
  for (const auto& b : net->named_buffers()) tensors[b.key()] = b.value();
  for (const auto& [name, t] : tensors) {
    h.Update(name);
    const torch::Tensor c = t.detach().to(torch::kCPU, torch::kFloat32).contiguous();
    for (int64_t s : c.sizes()) h.Update(&s, sizeof s);
    h.Update(c.data_ptr<float>(), c.numel() * sizeof(float));
  }
  return h.HexDigest();
}

bool WriteArchiveBytes(torch::serialize::OutputArchive& archive, const std::string& path,
                       std::string* error) {
  // Serialized in memory first: LibTorch's file writer aborts the process (a throw from a
  // destructor) when the disk is full, and says nothing useful when it cannot open the file.
  std::ostringstream bytes;
  archive.save_to(bytes);
  return WriteStringToFile(path, bytes.str(), error);
}

bool SaveModel(PoseNet& net, const std::string& path, std::string* error) {
  auto write = [&](const std::string& tmp, std::string* err) {
    torch::serialize::OutputArchive archive;
    net->save(archive);
    const std::string config = ToJson(net->config()).dump();
    archive.write("uafusion_config", c10::IValue(config));
    if (net->calibration())  // absent otherwise, so an uncalibrated model's bytes do not change
      archive.write("uafusion_calibration", c10::IValue(CalibrationJson(net)));
    archive.write("uafusion_sha256", c10::IValue(ModelDigest(net, config, CalibrationJson(net))));
    return WriteArchiveBytes(archive, tmp, err);
  };
  return WriteFileAtomically(path, "the model", write, error);
}

namespace {
// A file written before checksums has none and loads as it is; one with a checksum must match.
bool VerifyDigest(torch::serialize::InputArchive& archive, PoseNet& net, const std::string& config,
                  const std::string& path, std::string* error) {
  c10::IValue stored, calibration;
  if (!archive.try_read("uafusion_sha256", stored)) return true;
  const std::string calibration_json =
      archive.try_read("uafusion_calibration", calibration) && calibration.isString()
          ? calibration.toStringRef()
          : std::string();
  if (!stored.isString() || stored.toStringRef() != ModelDigest(net, config, calibration_json)) {
    *error = path + ": checksum mismatch (uafusion_sha256): the model file is damaged";
    return false;
  }
  return true;
}
}  // namespace

bool OpenCheckedArchive(const std::string& path, torch::serialize::InputArchive* archive,
                        std::string* error) {
  const std::string problem = ZipArchiveProblem(path, /*stored_only=*/true);
  if (!problem.empty()) {
    *error = path + ": damaged, or not a LibTorch archive (" + problem + ")";
    return false;
  }
  try {
    archive->load_from(path);
  } catch (const std::exception&) {
    *error = path + ": not a LibTorch archive (is it a uafusion model?)";
    return false;
  }
  return true;
}

std::string StoredModelDigest(const std::string& path) {
  torch::serialize::InputArchive archive;
  std::string error;
  if (!OpenCheckedArchive(path, &archive, &error)) return "";
  c10::IValue stored;
  return archive.try_read("uafusion_sha256", stored) && stored.isString() ? stored.toStringRef()
                                                                           : std::string();
}

std::optional<PoseNet> LoadModel(const std::string& path, std::string* error) {
  if (!std::filesystem::exists(path)) {
    *error = "model file not found: " + path;
    return std::nullopt;
  }
  torch::serialize::InputArchive archive;
  if (!OpenCheckedArchive(path, &archive, error)) return std::nullopt;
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
  if (!VerifyDigest(archive, net, config_value.toStringRef(), path, error)) return std::nullopt;
  net->eval();
  return net;
}

}  // namespace uafusion
