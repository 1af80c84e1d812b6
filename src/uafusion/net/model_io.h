// Model files: the network's parameters and buffers with its NetConfig as JSON (and, once
// `uafusion calibrate` has run, its sigma calibration as JSON), in one LibTorch archive, so that a
// model loads with no other file, and a SHA-256 of the config, the calibration and every tensor
// (uafusion_sha256), so that a damaged file is refused. Writes go to a temporary name, then rename.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "uafusion/net/pose_net.h"

namespace uafusion {

// The archive's bytes into path (serialized in memory, then written and checked); false with
// *error (the system's reason) on a write failure. Model files and checkpoints go through it.
bool WriteArchiveBytes(torch::serialize::OutputArchive& archive, const std::string& path,
                       std::string* error);

// Opens the LibTorch archive at path once its zip structure and every entry's CRC-32 check out
// (util/zip_archive_check.h), so that LibTorch never parses damaged bytes; false with *error
// naming the file. Model files and checkpoints are read through it.
bool OpenCheckedArchive(const std::string& path, torch::serialize::InputArchive* archive,
                        std::string* error);

// false with *error on a write failure.
bool SaveModel(PoseNet& net, const std::string& path, std::string* error);

// nullopt with *error on a missing file, a file that is not a uafusion model, a model of another
// config version, parameters that do not fit the config, or a checksum that does not match (a file
// written before checksums, without one, loads as it is).
std::optional<PoseNet> LoadModel(const std::string& path, std::string* error);

// SHA-256 over the texts (each with its length) and every parameter and buffer of net (name,
// shape, float32 bytes, in name order): what a model file (with its config and calibration JSON)
// and a training checkpoint (with its state JSON) store to prove their integrity.
std::string NetworkDigest(PoseNet& net, const std::vector<std::string>& texts);

// The checksum stored in a model file, if it has one (empty when not, or not a model archive).
std::string StoredModelDigest(const std::string& path);

}  // namespace uafusion
