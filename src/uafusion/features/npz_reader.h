// Reads NumPy .npy arrays, alone or inside an .npz archive (zip, stored or deflated), as
// written by numpy.save / numpy.savez(_compressed). libzip opens the archive; the .npy header is
// small enough that parsing it by hand beats a dependency (Debian has no npy library).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace uafusion {

struct NpyArray {
  std::vector<size_t> shape;  // C order
  std::vector<double> data;   // every supported dtype converted to double
  std::string dtype;          // the header's descr, e.g. "<f4"
  size_t NumElements() const;
};

// Parses one .npy file held in memory. On failure returns nullopt and sets *error.
std::optional<NpyArray> ParseNpy(const std::string& bytes, std::string* error);

// Reads every array of an .npz archive, keyed by name without ".npy".
std::optional<std::map<std::string, NpyArray>> ReadNpz(const std::string& path, std::string* error);

}  // namespace uafusion
