#include "uafusion/util/atomic_file.h"

#include <cerrno>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>

namespace uafusion {

std::string TemporaryPathFor(const std::string& path) { return path + ".tmp"; }

bool WriteFileAtomically(
    const std::string& path, const std::string& what,
    const std::function<bool(const std::string& tmp, std::string* error)>& write,
    std::string* error) {
  namespace fs = std::filesystem;
  // A device or a pipe (/dev/stdout, /dev/full, a FIFO) is written as it is: renaming a
  // temporary over it would replace the device node with a file, and its write errors would go
  // unseen.
  std::error_code status_ec;
  const fs::file_status st = fs::status(path, status_ec);
  const bool special =
      !status_ec && fs::exists(st) && !fs::is_regular_file(st) && !fs::is_directory(st);
  const std::string tmp = special ? path : TemporaryPathFor(path);
  auto fail = [&](const std::string& reason) {
    std::error_code ignored;
    if (!special) fs::remove(tmp, ignored);
    *error = path + ": cannot write " + what + " (" + reason.substr(0, 200) + ")";
    return false;
  };
  try {
    std::string reason;
    if (!write(tmp, &reason)) return fail(reason);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  if (special) return true;
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return fail(ec.message());
  return true;
}

bool WriteStringToFile(const std::string& path, const std::string& content, std::string* error) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << content;
  out.close();
  if (!out) *error = std::strerror(errno);
  return static_cast<bool>(out);
}

bool AppendStringToFile(const std::string& path, const std::string& what,
                        const std::string& content, std::string* error) {
  std::ofstream out(path, std::ios::binary | std::ios::app);
  out << content;
  out.close();
  if (!out) *error = path + ": cannot append to " + what + " (" + std::strerror(errno) + ")";
  return static_cast<bool>(out);
}

bool WriteStringAtomically(const std::string& path, const std::string& what,
                           const std::string& content, std::string* error) {
  return WriteFileAtomically(
      path, what,
      [&content](const std::string& tmp, std::string* err) {
        return WriteStringToFile(tmp, content, err);
      },
      error);
}

}  // namespace uafusion
