#include "uafusion/util/zip_archive_check.h"

#include <zip.h>

#include <filesystem>
#include <memory>
#include <vector>

namespace uafusion {

namespace {

// libzip's message for an error code.
std::string ZipError(int code) {
  zip_error_t e;
  zip_error_init_with_code(&e, code);
  std::string text = zip_error_strerror(&e);
  zip_error_fini(&e);
  return text;
}

// Reads entry i to its end in blocks (nothing is allocated from a claimed size); libzip compares
// the CRC-32 once the last byte is read.
std::string EntryProblem(zip_t* archive, zip_int64_t i) {
  std::unique_ptr<zip_file_t, decltype(&zip_fclose)> f(zip_fopen_index(archive, i, 0), &zip_fclose);
  if (!f) return zip_strerror(archive);
  std::vector<char> block(1 << 16);
  zip_int64_t got = 0;
  while ((got = zip_fread(f.get(), block.data(), block.size())) > 0) {
  }
  if (got < 0) return zip_file_strerror(f.get());
  return "";
}

}  // namespace

std::string ZipArchiveProblem(const std::string& path, bool stored_only) {
  int code = 0;
  std::unique_ptr<zip_t, decltype(&zip_close)> archive(
      zip_open(path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &code), &zip_close);
  if (!archive) return "not a whole zip archive (" + ZipError(code) + ")";
  std::error_code size_error;
  const auto file_bytes = std::filesystem::file_size(path, size_error);
  const zip_int64_t count = zip_get_num_entries(archive.get(), 0);
  for (zip_int64_t i = 0; i < count; ++i) {
    zip_stat_t st;
    if (zip_stat_index(archive.get(), i, 0, &st) != 0) return zip_strerror(archive.get());
    const std::string name = (st.valid & ZIP_STAT_NAME) ? st.name : "#" + std::to_string(i);
    if (stored_only && (size_error || !(st.valid & ZIP_STAT_SIZE) || st.size > file_bytes))
      return "entry " + name + " claims more bytes than the file holds";
    const std::string problem = EntryProblem(archive.get(), i);
    if (!problem.empty()) return "entry " + name + ": " + problem;
  }
  return "";
}

}  // namespace uafusion
