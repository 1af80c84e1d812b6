// FNV-1a over the bytes of every number added: the hash scripts/seeded_draws.sh compares between
// GCC and clang (bit for bit, so no tolerance; SHA-256 is not needed for a check run side by side).
#pragma once

#include <cstdint>
#include <cstring>

struct SeededHash {
  uint64_t h = 1469598103934665603ull;
  void Add(double x) {
    uint64_t b;
    std::memcpy(&b, &x, 8);
    for (int i = 0; i < 8; ++i) {
      h ^= (b >> (8 * i)) & 255;
      h *= 1099511628211ull;
    }
  }
  template <class Matrix>
  void AddAll(const Matrix& m) {
    for (int i = 0; i < m.size(); ++i) Add(m.data()[i]);
  }
};
