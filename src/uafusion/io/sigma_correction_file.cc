#include "uafusion/io/sigma_correction_file.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "uafusion/estimators/essential_ransac.h"
#include "uafusion/util/atomic_file.h"
#include "uafusion/util/json_number.h"
#include "uafusion/util/sha256.h"

namespace uafusion {

namespace {

constexpr const char* kFormat = "uafusion_sigma_correction";

}  // namespace

std::string SigmaCorrectionDigest(nlohmann::json j) {
  j.erase("sha256");
  Sha256 sha;
  sha.Update(j.dump());
  return sha.HexDigest();
}

nlohmann::json SigmaCorrectionToJson(const SigmaCorrection& c, const nlohmann::json& report) {
  nlohmann::json weights = nlohmann::json::object();
  for (int k = 0; k < kNumPoseParams; ++k) {
    nlohmann::json row = nlohmann::json::array();
    for (int f = 0; f < kSigmaFeatures; ++f) row.push_back(c.weights(k, f));
    weights[kPoseParamNames[k]] = row;
  }
  nlohmann::json j = {{"format", kFormat},
                      {"version", 1},
                      {"features", SigmaFeatureNames()},
                      {"weights", weights},
                      {"max_log_scale", c.max_log_scale},
                      {"scale_by_residual_variance", c.scale_by_residual_variance},
                      {"ransac", c.ransac},
                      {"translation_floor", c.translation_floor},
                      {"max_translation_floor", c.max_translation_floor},
                      {"source", c.source},
                      {"fit_samples", c.fit_samples},
                      {"report", report}};
  j["sha256"] = SigmaCorrectionDigest(j);
  return j;
}

SigmaCorrection SigmaCorrectionFromJson(const nlohmann::json& j) {
  if (!j.is_object() || j.value("format", "") != kFormat)
    throw std::invalid_argument("not a uafusion sigma correction (format field)");
  if (!j.contains("sha256") || j["sha256"] != SigmaCorrectionDigest(j))
    throw std::invalid_argument("checksum mismatch: the file is damaged or was edited");
  if (j.at("features").get<std::vector<std::string>>() != SigmaFeatureNames())
    throw std::invalid_argument("its features are not this version's (refit it: fit-sigma)");
  SigmaCorrection c;
  try {
    for (int k = 0; k < kNumPoseParams; ++k) {
      const auto row = j.at("weights").at(kPoseParamNames[k]).get<std::vector<double>>();
      if (row.size() != kSigmaFeatures)
        throw std::invalid_argument(std::string("weights.") + kPoseParamNames[k] +
                                    ": wrong length");
      for (int f = 0; f < kSigmaFeatures; ++f) c.weights(k, f) = row[f];
    }
    c.max_log_scale = j.at("max_log_scale").get<double>();
    c.scale_by_residual_variance = j.at("scale_by_residual_variance").get<bool>();
    // Files from before the floor have none.
    c.translation_floor = j.value("translation_floor", 0.0);
    c.max_translation_floor = j.value("max_translation_floor", c.max_translation_floor);
    c.ransac = j.value("ransac", "");  // files from before the field: not recorded
    if (!c.ransac.empty() && !RansacMethodFromString(c.ransac))
      throw std::invalid_argument("ransac: unknown method '" + c.ransac + "'");
    c.source = j.value("source", "");
    c.fit_samples = JsonInteger<int>(j, "fit_samples", 0);
    c.sha256 = j.at("sha256").get<std::string>();  // checked above
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("sigma correction: ") + e.what());
  }
  c.Check();
  return c;
}

std::optional<SigmaCorrection> LoadSigmaCorrection(const std::string& path, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open the sigma correction";
    return std::nullopt;
  }
  try {
    SigmaCorrection c = SigmaCorrectionFromJson(nlohmann::json::parse(in));
    c.file = path;
    return c;
  } catch (const std::exception& e) {
    *error = path + ": " + e.what();
    return std::nullopt;
  }
}

std::optional<SigmaCorrection> ResolveSigmaCorrection(const std::string& choice,
                                                      const std::string& shipped, bool unscaled,
                                                      std::string* error) {
  if (choice == "none") return SigmaCorrection{};
  const bool automatic = choice == "auto";
  const std::string path = automatic ? shipped : choice;
  if (automatic && (unscaled || !std::filesystem::exists(path))) return SigmaCorrection{};
  auto c = LoadSigmaCorrection(path, error);
  if (!c) return std::nullopt;
  if (const std::string why = SigmaCorrectionSigmaMismatch(*c, unscaled); !why.empty()) {
    *error = path + " was " + why;
    return std::nullopt;
  }
  return c;
}

bool SaveSigmaCorrection(const SigmaCorrection& c, const nlohmann::json& report,
                         const std::string& path, std::string* error) {
  const std::string text = SigmaCorrectionToJson(c, report).dump(1) + "\n";
  return WriteStringAtomically(path, "the sigma correction", text, error);
}

}  // namespace uafusion
