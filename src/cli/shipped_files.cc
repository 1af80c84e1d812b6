#include "shipped_files.h"

#include <cstdlib>
#include <filesystem>

namespace uafusion::cli {

namespace fs = std::filesystem;

std::string FindShippedFile(const std::string& name, const char* env_var) {
  if (const char* env = std::getenv(env_var); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    for (const fs::path& dir :
         {exe.parent_path() / "models", exe.parent_path().parent_path() / "models",
          exe.parent_path().parent_path() / "share/uafusion/models"}) {
      const fs::path p = dir / name;
      if (fs::exists(p, ec)) return p.string();
    }
  return "models/" + name;
}

}  // namespace uafusion::cli
