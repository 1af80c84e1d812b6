#include "uafusion/io/pairs_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

namespace uafusion {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "uafusion_pairs_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

const char* kGood =
    "# comment\n"
    "\n"
    "a.png b.png 0 1 500 0 320 0 510 240 0 0 1 600 0 300 0 600 250 0 0 1 "
    "1 0 0 0.5 0 1 0 0 0 0 1 0.1 0 0 0 1\n"
    "c.png d.png\n";

TEST(PairsFile, ReadsFullAndShortLines) {
  std::string err;
  const auto path = Write("good.txt", kGood);
  const auto pairs = ReadPairsFile(path, &err);
  ASSERT_TRUE(pairs.has_value()) << err;
  ASSERT_EQ(pairs->size(), 2u);
  const PairRecord& p = (*pairs)[0];
  EXPECT_EQ(p.line, 3);
  EXPECT_EQ(p.image0, (std::filesystem::path(path).parent_path() / "a.png").string());
  EXPECT_EQ(p.rot1, 1);
  EXPECT_TRUE(p.has_intrinsics && p.has_ground_truth);
  EXPECT_DOUBLE_EQ(p.camera0.fy, 510);
  EXPECT_DOUBLE_EQ(p.camera1.cx, 300);
  EXPECT_DOUBLE_EQ(p.cam1_from_cam0(0, 3), 0.5);
  EXPECT_FALSE((*pairs)[1].has_intrinsics);
}

TEST(PairsFile, ByteOrderMarkIsNotPartOfTheFirstName) {
  std::string err;
  const auto path = Write("bom.txt", std::string("\xEF\xBB\xBF") + "a.png b.png\n");
  const auto pairs = ReadPairsFile(path, &err);
  ASSERT_TRUE(pairs.has_value()) << err;
  ASSERT_EQ(pairs->size(), 1u);
  EXPECT_EQ((*pairs)[0].image0, (std::filesystem::path(path).parent_path() / "a.png").string());
}

TEST(PairsFile, MalformedLinesNameTheLine) {
  std::string err;
  EXPECT_FALSE(ReadPairsFile(Write("short.txt", "# x\na.png b.png 0\n"), &err).has_value());
  EXPECT_NE(err.find("short.txt:2:"), std::string::npos) << err;
  EXPECT_FALSE(
      ReadPairsFile(
          Write("nan.txt", "a b 0 0 500 0 320 0 500 240 0 0 1 500 0 320 0 5x0 240 0 0 1\n"), &err)
          .has_value());
  EXPECT_NE(err.find(":1:"), std::string::npos) << err;
  EXPECT_FALSE(
      ReadPairsFile(
          Write("focal.txt", "a b 0 0 -500 0 320 0 500 240 0 0 1 500 0 320 0 500 240 0 0 1\n"),
          &err)
          .has_value());
  EXPECT_NE(err.find("focal"), std::string::npos) << err;
  EXPECT_FALSE(ReadPairsFile(Write("rot.txt",
                                   "a b 0 0 500 0 320 0 500 240 0 0 1 500 0 320 0 500 240 0 0 1 "
                                   "2 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n"),
                             &err)
                   .has_value());
  EXPECT_NE(err.find("not a rotation"), std::string::npos) << err;
  // rot far beyond an int: an error, not an out-of-range cast (undefined behaviour).
  EXPECT_FALSE(ReadPairsFile(Write("bigrot.txt", "a b 1e12 0\n"), &err).has_value());
  EXPECT_NE(err.find("rot0/rot1"), std::string::npos) << err;
  // A translation whose norm overflows: an error, not a NaN error later.
  EXPECT_FALSE(ReadPairsFile(Write("bigt.txt",
                                   "a b 0 0 500 0 320 0 500 240 0 0 1 500 0 320 0 500 240 0 0 1 "
                                   "1 0 0 1e308 0 1 0 1e308 0 0 1 0 0 0 0 1\n"),
                             &err)
                   .has_value());
  EXPECT_NE(err.find("translation is out of range"), std::string::npos) << err;
  // Finite entries whose products overflow: R R^T holds inf - inf = NaN and det(R) = +inf, which
  // "norm > 1e-3 || det < 0" let through (found by the pairs-file fuzz target's invariant).
  EXPECT_FALSE(ReadPairsFile(Write("nanrot.txt",
                                   "a b 0 0 500 0 320 0 500 240 0 0 1 500 0 320 0 500 240 0 0 1 "
                                   "1e200 1e200 0 0 1e200 -1e200 0 0 0 0 -1 0 0 0 0 1\n"),
                             &err)
                   .has_value());
  EXPECT_NE(err.find("not a rotation"), std::string::npos) << err;
  EXPECT_FALSE(ReadPairsFile("/nonexistent/pairs.txt", &err).has_value());
  EXPECT_NE(err.find("cannot open"), std::string::npos);
}

// The one check every reader's record passes (PairRecordProblem): each rule on its own.
TEST(PairsFile, RecordProblemNamesEachRule) {
  PairRecord r;
  EXPECT_EQ(PairRecordProblem(r), "");
  r.has_intrinsics = true;
  r.camera0 = r.camera1 = Camera{500, 500, 320, 240};
  EXPECT_EQ(PairRecordProblem(r), "");
  r.camera1.fy = 0.0;
  EXPECT_NE(PairRecordProblem(r).find("focal"), std::string::npos);
  r.camera1.fy = 500.0;
  r.has_ground_truth = true;
  EXPECT_EQ(PairRecordProblem(r), "");
  r.cam1_from_cam0(0, 3) = std::numeric_limits<double>::infinity();
  EXPECT_NE(PairRecordProblem(r).find("translation"), std::string::npos);
  r.cam1_from_cam0(0, 3) = 0.0;
  r.cam1_from_cam0(3, 0) = 1.0;
  EXPECT_NE(PairRecordProblem(r).find("last row"), std::string::npos);
  r.cam1_from_cam0(3, 0) = 0.0;
  r.cam1_from_cam0(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(PairRecordProblem(r).find("not a rotation"), std::string::npos);
  r.cam1_from_cam0.topLeftCorner<3, 3>() = -Eigen::Matrix3d::Identity();  // a reflection
  EXPECT_NE(PairRecordProblem(r).find("not a rotation"), std::string::npos);
}

}  // namespace
}  // namespace uafusion
