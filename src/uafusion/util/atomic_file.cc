#include "uafusion/util/atomic_file.h"

#include <exception>
#include <filesystem>

namespace uafusion {

std::string TemporaryPathFor(const std::string& path) { return path + ".tmp"; }

bool WriteFileAtomically(
    const std::string& path, const std::string& what,
    const std::function<bool(const std::string& tmp, std::string* error)>& write,
    std::string* error) {
  namespace fs = std::filesystem;
  const std::string tmp = TemporaryPathFor(path);
  auto fail = [&](const std::string& reason) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    *error = path + ": cannot write " + what + " (" + reason.substr(0, 200) + ")";
    return false;
  };
  try {
    std::string reason;
    if (!write(tmp, &reason)) return fail(reason);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return fail(ec.message());
  return true;
}

}  // namespace uafusion
