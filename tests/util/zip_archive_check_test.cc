#include "uafusion/util/zip_archive_check.h"

#include <gtest/gtest.h>
#include <zip.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "test_util.h"

namespace uafusion {
namespace {

namespace fs = std::filesystem;

// A zip archive of (name, bytes) entries, stored (as LibTorch writes them) or deflated.
void WriteZip(const fs::path& path, const std::vector<std::pair<std::string, std::string>>& entries,
              bool deflated) {
  int code = 0;
  zip_t* z = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
  ASSERT_NE(z, nullptr);
  for (const auto& [name, bytes] : entries) {
    zip_source_t* src = zip_source_buffer(z, bytes.data(), bytes.size(), 0);
    const zip_int64_t i = zip_file_add(z, name.c_str(), src, ZIP_FL_OVERWRITE);
    ASSERT_GE(i, 0);
    zip_set_file_compression(z, zip_uint64_t(i), deflated ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 0);
  }
  ASSERT_EQ(zip_close(z), 0);
}

std::string Slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

void Spit(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

TEST(ZipArchiveCheck, AWholeArchivePassesAndADamagedEntryIsNamed) {
  const fs::path d = testing::FreshTestDir("zip_check", "entries");
  const std::string data(5000, 'x'), pickle = "pickled type tags";
  WriteZip(d / "a.zip", {{"archive/data.pkl", pickle}, {"archive/data/0", data}}, false);
  EXPECT_EQ(ZipArchiveProblem((d / "a.zip").string(), true), "");
  // One byte of the second entry's data: its CRC-32 no longer matches.
  std::string bytes = Slurp(d / "a.zip");
  const size_t at = bytes.find(data) + 1234;
  ASSERT_NE(at, std::string::npos + 1234);
  bytes[at] = 'y';
  Spit(d / "flipped.zip", bytes);
  const std::string why = ZipArchiveProblem((d / "flipped.zip").string(), true);
  EXPECT_NE(why.find("entry archive/data/0"), std::string::npos) << why;
  EXPECT_NE(why.find("CRC"), std::string::npos) << why;
}

TEST(ZipArchiveCheck, CutJunkAndOverClaimingFilesAreRefused) {
  const fs::path d = testing::FreshTestDir("zip_check", "refused");
  WriteZip(d / "a.zip", {{"a", std::string(3000, 'a')}}, false);
  const std::string bytes = Slurp(d / "a.zip");
  Spit(d / "cut.zip", bytes.substr(0, bytes.size() / 2));
  EXPECT_NE(ZipArchiveProblem((d / "cut.zip").string(), true).find("not a whole zip archive"),
            std::string::npos);
  Spit(d / "junk.zip", "junk");
  EXPECT_NE(ZipArchiveProblem((d / "junk.zip").string(), true).find("not a whole zip archive"),
            std::string::npos);
  EXPECT_NE(ZipArchiveProblem((d / "missing.zip").string(), true), "");
  // A deflated megabyte of zeros claims far more than the file holds: refused unread where
  // entries are stored, read whole otherwise.
  WriteZip(d / "zeros.zip", {{"zeros", std::string(1 << 20, '\0')}}, true);
  ASSERT_LT(fs::file_size(d / "zeros.zip"), 1u << 16);
  EXPECT_NE(ZipArchiveProblem((d / "zeros.zip").string(), true).find("claims more bytes"),
            std::string::npos);
  EXPECT_EQ(ZipArchiveProblem((d / "zeros.zip").string(), false), "");
}

}  // namespace
}  // namespace uafusion
