// The file a SigmaCorrection (pipeline/sigma_correction.h) lives in: JSON with the weights by
// feature name, what they were fitted on, the fit's report, and a SHA-256 of the content that the
// loader verifies (a damaged file is refused, not used with other numbers).
//
//   {"format": "uafusion_sigma_correction", "version": 1,
//    "features": ["bias", ...], "weights": {"alpha": [...14], ..., "roll": [...]},
//    "max_log_scale": 9.2, "scale_by_residual_variance": true, "ransac": "lo-ransac",
//    "translation_floor": 2.24, "max_translation_floor": 1.0,
//    "source": "...", "fit_samples": N, "report": {...}, "sha256": "..."}
//
// The two floor fields came later within version 1: a file without them has no floor. A binary
// from before them ignores them (it gives the factor's sigma alone). So did "ransac", the RANSAC
// the file was fitted with: a file without it says nothing of its RANSAC.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "uafusion/pipeline/sigma_correction.h"

namespace uafusion {

// The checksum stored as "sha256": SHA-256 of everything but itself, in nlohmann's sorted-key dump.
std::string SigmaCorrectionDigest(nlohmann::json j);
// `report` is stored as given (the fitting command's coverage tables).
nlohmann::json SigmaCorrectionToJson(const SigmaCorrection& c, const nlohmann::json& report);
// Throws std::invalid_argument naming what is wrong (field, feature list, checksum).
SigmaCorrection SigmaCorrectionFromJson(const nlohmann::json& j);

// nullopt with *error "PATH: reason" on a missing, unreadable or malformed file.
std::optional<SigmaCorrection> LoadSigmaCorrection(const std::string& path, std::string* error);
// What a user's choice of correction means: "none" is the first-order sigma (no correction);
// "auto" is `shipped` when that file exists and `unscaled` is off (it was fitted on the scaled
// sigma), else none; anything else is a file. nullopt with *error on a bad file, or on one fitted
// on the other sigma (scaled or not) than `unscaled` asks for.
std::optional<SigmaCorrection> ResolveSigmaCorrection(const std::string& choice,
                                                      const std::string& shipped, bool unscaled,
                                                      std::string* error);
// Written atomically; false with *error on failure.
bool SaveSigmaCorrection(const SigmaCorrection& c, const nlohmann::json& report,
                         const std::string& path, std::string* error);

}  // namespace uafusion
