#include "uafusion/util/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace uafusion {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream f(p);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

bool WriteText(const std::string& path, const std::string& text, std::string* error) {
  std::ofstream f(path);
  f << text;
  if (!f) *error = "stream failed";
  return bool(f);
}

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("uafusion_atomic_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(AtomicFile, WritesThroughATemporaryAndLeavesNoTrace) {
  const std::string path = (dir_ / "a.txt").string();
  std::string seen_tmp, error;
  ASSERT_TRUE(WriteFileAtomically(
      path, "the file",
      [&](const std::string& tmp, std::string* e) {
        seen_tmp = tmp;
        EXPECT_FALSE(fs::exists(path));  // nothing under the final name while writing
        return WriteText(tmp, "hello", e);
      },
      &error))
      << error;
  EXPECT_EQ(seen_tmp, TemporaryPathFor(path));
  EXPECT_EQ(Slurp(path), "hello");
  EXPECT_FALSE(fs::exists(seen_tmp));
}

TEST_F(AtomicFile, AFailedWriteKeepsTheOldFileAndRemovesTheTemporary) {
  const std::string path = (dir_ / "b.txt").string();
  std::string error;
  ASSERT_TRUE(WriteFileAtomically(
      path, "the file", [](const std::string& t, std::string* e) { return WriteText(t, "old", e); },
      &error));
  // Fails after writing part of the content: by returning false, and by throwing.
  EXPECT_FALSE(WriteFileAtomically(
      path, "the file",
      [](const std::string& t, std::string* e) {
        WriteText(t, "half", e);
        *e = "disk full";
        return false;
      },
      &error));
  EXPECT_EQ(error, path + ": cannot write the file (disk full)");
  EXPECT_FALSE(WriteFileAtomically(
      path, "the model",
      [](const std::string& t, std::string* e) -> bool {
        WriteText(t, "half", e);
        throw std::runtime_error("boom");
      },
      &error));
  EXPECT_EQ(error, path + ": cannot write the model (boom)");
  EXPECT_EQ(Slurp(path), "old");
  EXPECT_FALSE(fs::exists(TemporaryPathFor(path)));
}

// A full disk: the error is reported and the device stays a device (a rename over it as root
// would have replaced /dev/full with a file).
TEST_F(AtomicFile, ADeviceIsWrittenInPlaceAndItsErrorsReported) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  std::string error;
  const bool ok = WriteFileAtomically(
      "/dev/full", "the test",
      [](const std::string& tmp, std::string* err) {
        std::ofstream f(tmp);
        f << std::string(1 << 16, 'x');
        f.close();
        if (!f) *err = "write failed";
        return bool(f);
      },
      &error);
  EXPECT_FALSE(ok);
  EXPECT_NE(error.find("/dev/full: cannot write the test"), std::string::npos) << error;
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  EXPECT_FALSE(fs::exists("/dev/full.tmp"));
}

TEST_F(AtomicFile, AMissingFolderIsAnErrorNotACrash) {
  const std::string path = (dir_ / "no" / "such" / "c.txt").string();
  std::string error;
  EXPECT_FALSE(WriteFileAtomically(
      path, "the file", [](const std::string& t, std::string* e) { return WriteText(t, "x", e); },
      &error));
  EXPECT_NE(error.find("cannot write the file"), std::string::npos);
  EXPECT_FALSE(fs::exists(path));
}

}  // namespace
}  // namespace uafusion
