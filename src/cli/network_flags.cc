#include "network_flags.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "commands.h"

namespace uafusion::cli {

namespace fs = std::filesystem;

std::string DefaultModelPath() {
  if (const char* env = std::getenv("UAFUSION_MODEL"); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    for (const fs::path& dir : {exe.parent_path(), exe.parent_path().parent_path()}) {
      const fs::path p = dir / "models" / "uafusion_default.pt";
      if (fs::exists(p)) return p.string();
    }
  return "models/uafusion_default.pt";
}

#ifdef UAFUSION_WITH_TORCH

PoseNet LoadNetworkOrThrow(const std::string& path) {
  std::string err;
  auto net = LoadModel(path.empty() ? DefaultModelPath() : path, &err);
  if (!net) throw CommandError(err);
  return *net;
}

#endif

}  // namespace uafusion::cli
