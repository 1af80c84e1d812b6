#include "uafusion/features/match_import.h"

#include <gtest/gtest.h>
#include <zip.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include "uafusion/features/npz_reader.h"

namespace uafusion {
namespace {

std::filesystem::path Dir() {
  const auto d = std::filesystem::temp_directory_path() / "uafusion_match_import_test";
  std::filesystem::create_directories(d);
  return d;
}

// An .npy file as numpy.save writes it (format 1.0, little-endian).
std::string Npy(const std::string& descr, const std::string& shape, const void* data,
                size_t bytes) {
  std::string header =
      "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
  while ((10 + header.size() + 1) % 64) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY";
  out += '\x01';
  out += '\x00';
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  out.append(static_cast<const char*>(data), bytes);
  return out;
}

void WriteNpz(const std::string& path,
              const std::vector<std::pair<std::string, std::string>>& entries, bool deflate) {
  std::filesystem::remove(path);
  int err = 0;
  zip_t* z = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
  ASSERT_NE(z, nullptr);
  std::vector<std::string> keep;
  for (const auto& [name, bytes] : entries) {
    keep.push_back(bytes);
    zip_source_t* s = zip_source_buffer(z, keep.back().data(), keep.back().size(), 0);
    const zip_int64_t idx = zip_file_add(z, (name + ".npy").c_str(), s, ZIP_FL_OVERWRITE);
    ASSERT_GE(idx, 0);
    zip_set_file_compression(z, idx, deflate ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 0);
  }
  ASSERT_EQ(zip_close(z), 0);
}

TEST(MatchImport, SuperGlueNpzStoredAndDeflated) {
  const float k0[] = {10, 20, 30, 40, 50, 60};  // 3 keypoints
  const float k1[] = {11, 21, 31, 41};          // 2 keypoints
  const int64_t m[] = {1, -1, 0};               // kp0[0] -> kp1[1], kp0[2] -> kp1[0]
  const float conf[] = {0.9f, 0.0f, 0.5f};
  for (bool deflate : {false, true}) {
    const std::string path = (Dir() / (deflate ? "d.npz" : "s.npz")).string();
    WriteNpz(path,
             {{"keypoints0", Npy("<f4", "(3, 2)", k0, sizeof k0)},
              {"keypoints1", Npy("<f4", "(2, 2)", k1, sizeof k1)},
              {"matches", Npy("<i8", "(3,)", m, sizeof m)},
              {"match_confidence", Npy("<f4", "(3,)", conf, sizeof conf)}},
             deflate);
    std::string err;
    const auto c = ImportMatches(path, &err);
    ASSERT_TRUE(c.has_value()) << err;
    ASSERT_EQ(c->size(), 2u);
    EXPECT_EQ(c->x0[0], Eigen::Vector2d(10, 20));
    EXPECT_EQ(c->x1[0], Eigen::Vector2d(31, 41));
    EXPECT_EQ(c->x0[1], Eigen::Vector2d(50, 60));
    EXPECT_EQ(c->x1[1], Eigen::Vector2d(11, 21));
    EXPECT_NEAR(c->score[0], 0.9, 1e-6);
  }
}

TEST(MatchImport, NpzErrorsAreNamed) {
  const float k0[] = {10, 20};
  const int64_t bad[] = {5};
  const std::string path = (Dir() / "bad.npz").string();
  WriteNpz(path,
           {{"keypoints0", Npy("<f4", "(1, 2)", k0, sizeof k0)},
            {"keypoints1", Npy("<f4", "(1, 2)", k0, sizeof k0)},
            {"matches", Npy("<i8", "(1,)", bad, sizeof bad)}},
           false);
  std::string err;
  EXPECT_FALSE(ImportMatches(path, &err).has_value());
  EXPECT_NE(err.find("out of range"), std::string::npos) << err;
  WriteNpz(path, {{"keypoints0", Npy("<f4", "(1, 2)", k0, sizeof k0)}}, false);
  EXPECT_FALSE(ImportMatches(path, &err).has_value());
  EXPECT_NE(err.find("missing array 'keypoints1'"), std::string::npos) << err;
  std::ofstream(Dir() / "junk.npz") << "not a zip";
  EXPECT_FALSE(ImportMatches((Dir() / "junk.npz").string(), &err).has_value());
  EXPECT_NE(err.find("junk.npz"), std::string::npos) << err;
  // A truncated array inside a valid archive.
  const std::string trunc = Npy("<f4", "(4, 2)", k0, sizeof k0);
  WriteNpz(path, {{"keypoints0", trunc}}, false);
  EXPECT_FALSE(ReadNpz(path, &err).has_value());
  EXPECT_NE(err.find("truncated"), std::string::npos) << err;
}

// Headers that claim more elements than size_t holds, or than the data has: one-line errors, not a
// crash, an out-of-bounds read or an exception from the parser.
TEST(MatchImport, HugeShapesAreErrors) {
  const float k0[] = {10, 20, 30, 40};
  const int64_t m[] = {0, 1};
  const std::string path = (Dir() / "huge.npz").string();
  for (const char* shape : {"(9223372036854775808, 2)", "(9223372036854775809, 2)",
                            "(4611686018427387904, 2)", "(99999999999999999999999, 2)",
                            "(3037000500, 3037000500, 2)"}) {
    WriteNpz(path,
             {{"keypoints0", Npy("<f4", "(2, 2)", k0, sizeof k0)},
              {"keypoints1", Npy("<f4", shape, k0, sizeof k0)},
              {"matches", Npy("<i8", "(2,)", m, sizeof m)}},
             false);
    std::string err;
    EXPECT_FALSE(ImportMatches(path, &err).has_value()) << shape;
    EXPECT_TRUE(err.find("too large") != std::string::npos ||
                err.find("truncated") != std::string::npos)
        << shape << ": " << err;
  }
}

// An entry's uncompressed size is allocated before it is read. Found by the npz fuzz target: a
// central directory claiming 4 GB made a 300-byte file allocate 4 GB.
TEST(MatchImport, AnEntryClaimingMoreThanTheArchiveHoldsIsRefused) {
  const float k0[] = {10, 20, 30, 40};
  const std::string path = (Dir() / "claim.npz").string();
  WriteNpz(path, {{"keypoints0", Npy("<f4", "(2, 2)", k0, sizeof k0)}}, false);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const size_t central = bytes.find("PK\x01\x02");
  ASSERT_NE(central, std::string::npos);
  for (int b = 0; b < 4; ++b) bytes[central + 24 + b] = '\xf0';  // uncompressed size 0xf0f0f0f0
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  std::string err;
  EXPECT_FALSE(ReadNpz(path, &err).has_value());
  EXPECT_NE(err.find("claims more data than the archive holds"), std::string::npos) << err;
  // The compressed size is a claim too (fuzz target: 702 bytes allocated 1 GB for 12 s): both
  // sizes forged, 2 GB compressed and 200 MB uncompressed, in a file of some 300 bytes.
  const std::string two_gb("\x00\x00\x00\x80", 4), mb200("\x00\x00\x80\x0c", 4);
  bytes.replace(central + 20, 4, two_gb);
  bytes.replace(central + 24, 4, mb200);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  EXPECT_FALSE(ReadNpz(path, &err).has_value());
  EXPECT_NE(err.find("claims more data than the archive holds"), std::string::npos) << err;
}

// Found by the npz fuzz target (UBSan, float-cast-overflow): a float matches array holding NaN
// was cast to an index.
TEST(MatchImport, AMatchIndexThatIsNotAnIntegerIsAnError) {
  const float k[] = {10, 20, 30, 40};
  const std::string path = (Dir() / "nanindex.npz").string();
  for (const float bad : {std::numeric_limits<float>::quiet_NaN(), 0.5f}) {
    const float m[] = {0, bad};
    WriteNpz(path,
             {{"keypoints0", Npy("<f4", "(2, 2)", k, sizeof k)},
              {"keypoints1", Npy("<f4", "(2, 2)", k, sizeof k)},
              {"matches", Npy("<f4", "(2,)", m, sizeof m)}},
             false);
    std::string err;
    EXPECT_FALSE(ImportMatches(path, &err).has_value()) << bad;
    EXPECT_NE(err.find("matches[1] is not an integer index"), std::string::npos) << err;
  }
}

// Found by the npy fuzz target: a 60 KB header crashed (stack overflow in libstdc++'s regex).
TEST(MatchImport, AnOverlongNpyHeaderIsAnErrorNotACrash) {
  std::string header = "{'descr': '<" + std::string(60000, 'a') + "', 'shape': (2,), }";
  header.resize(64 * ((header.size() + 11) / 64 + 1) - 11, ' ');
  header += '\n';
  std::string bytes = "\x93NUMPY\x01";
  bytes += '\0';
  bytes += static_cast<char>(header.size() & 0xff);
  bytes += static_cast<char>(header.size() >> 8);
  bytes += header + std::string(16, '\0');
  std::string err;
  EXPECT_FALSE(ParseNpy(bytes, &err).has_value());
  EXPECT_NE(err.find("header is too long"), std::string::npos) << err;
}

TEST(MatchImport, TextFile) {
  const auto path = Dir() / "m.txt";
  std::ofstream(path) << "# x0 y0 x1 y1 score\n1 2 3 4\n5 6 7 8 0.5  # trailing comment\n\n";
  std::string err;
  const auto c = ImportMatches(path.string(), &err);
  ASSERT_TRUE(c.has_value()) << err;
  ASSERT_EQ(c->size(), 2u);
  EXPECT_EQ(c->x1[1], Eigen::Vector2d(7, 8));
  EXPECT_DOUBLE_EQ(c->score[1], 0.5);
  std::ofstream(path) << "1 2 3 4\n1 2 3\n";
  EXPECT_FALSE(ImportMatches(path.string(), &err).has_value());
  EXPECT_NE(err.find("m.txt:2:"), std::string::npos) << err;
  // Finite but far beyond any image: an error, not a NaN pose later.
  std::ofstream(path) << "1 2 3 4\n1e300 2 3 4\n";
  EXPECT_FALSE(ImportMatches(path.string(), &err).has_value());
  EXPECT_NE(err.find("m.txt:2: coordinates must be finite pixels"), std::string::npos) << err;
  std::ofstream(path) << "1 2 3 x\n";
  EXPECT_FALSE(ImportMatches(path.string(), &err).has_value());
  EXPECT_NE(err.find("m.txt:1:"), std::string::npos) << err;
  EXPECT_FALSE(ImportMatches("/nonexistent.txt", &err).has_value());
}

}  // namespace
}  // namespace uafusion
