// SHA-256 through OpenSSL's libcrypto: the checksum model files carry (net/model_io.cc), so that
// a damaged file is refused instead of giving other numbers.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

namespace uafusion {

class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;

  void Update(const void* data, size_t bytes);
  void Update(const std::string& s) { Update(s.data(), s.size()); }
  std::string HexDigest();  // 64 lowercase hex digits; the object is spent after it

 private:
  struct Context;
  std::unique_ptr<Context> ctx_;
};

}  // namespace uafusion
