// Helpers shared by the fuzz targets. A target gets raw bytes; most of our parsers read files (and
// the directory readers several), so the bytes go to scratch files first. A NUL byte separates the
// files of a multi-file input: text formats hold none, so a mutation that inserts one moves bytes
// from one file to the next, which is what the fuzzer should explore.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "uafusion/features/correspondences.h"
#include "uafusion/io/pairs_file.h"

namespace uafusion::fuzz {

// A folder of this process's own, on tmpfs where there is one (a file per execution is written).
inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    namespace fs = std::filesystem;
    const fs::path base =
        fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    const fs::path d = base / ("uafusion_fuzz_" + std::to_string(getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

// Writes bytes to ScratchDir()/name (sub-folders created) and returns its path.
inline std::string WriteScratch(const std::string& name, const std::string& bytes) {
  const std::filesystem::path p = ScratchDir() / name;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), std::streamsize(bytes.size()));
  return p.string();
}

// The input cut at NUL bytes into exactly `parts` strings (the last takes the rest, missing ones
// are empty).
inline std::vector<std::string> SplitInput(const uint8_t* data, size_t size, size_t parts) {
  std::vector<std::string> out(parts);
  size_t k = 0;
  for (size_t i = 0; i < size; ++i) {
    if (data[i] == 0 && k + 1 < parts) {
      ++k;
      continue;
    }
    out[k].push_back(char(data[i]));
  }
  return out;
}

inline std::string AsString(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// What a parser that accepted its input promises, checked after every successful parse: a broken
// promise is a finding like a crash (__builtin_trap stops libFuzzer and the standalone driver).
inline void ExpectSane(const Correspondences& m) {
  if (m.x1.size() != m.x0.size() || (!m.score.empty() && m.score.size() != m.x0.size()))
    __builtin_trap();
  for (size_t i = 0; i < m.size(); ++i)
    if (!m.x0[i].allFinite() || !m.x1[i].allFinite()) __builtin_trap();
}

// Every record passes the check each reader's records must pass (io/pairs_file.h).
inline void ExpectSane(const std::vector<PairRecord>& pairs) {
  for (const PairRecord& r : pairs)
    if (!PairRecordProblem(r).empty()) __builtin_trap();
}

}  // namespace uafusion::fuzz
