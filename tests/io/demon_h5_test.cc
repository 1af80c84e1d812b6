#include "uafusion/io/demon_h5.h"

#include <gtest/gtest.h>
#include <lz4.h>
#include <sys/resource.h>
#include <webp/encode.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>

#include "uafusion/io/dataset_readers.h"
#include "uafusion/io/hdf5_file.h"
#include "uafusion/io/pair_images.h"

namespace uafusion {
namespace {

namespace fs = std::filesystem;

fs::path TempFile(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("uafusion_demon_test_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d / name;
}

Eigen::Matrix4d CamFromWorld(int k) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(0.1 + 0.07 * k, Eigen::Vector3d(0.2, 1, 0.1).normalized())
          .toRotationMatrix();
  T.topRightCorner<3, 1>() << 0.2 * k, -0.1, 0.05 * k;
  return T;
}

cv::Mat TestImage(int k) {
  cv::Mat img(24, 32, CV_8UC3);
  cv::RNG rng(100 + k);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);
  return img;
}

void WriteBlob(hid_t file, const std::string& path, const std::vector<uint8_t>& bytes) {
  const std::vector<int8_t> s(bytes.begin(), bytes.end());
  ASSERT_TRUE(h5::WriteAll<int8_t>(file, path, {s.size()}, s.data()));
}

// A view group as DeMoN writes it: WebP image, LZ4 float16 depth, 17-double camera.
void WriteView(hid_t file, const std::string& view, int k, bool bad_camera = false) {
  const cv::Mat img = TestImage(k);
  uint8_t* webp = nullptr;
  const size_t n = WebPEncodeLosslessBGR(img.data, img.cols, img.rows, img.step, &webp);
  ASSERT_GT(n, 0u);
  WriteBlob(file, view + "/image", std::vector<uint8_t>(webp, webp + n));
  WebPFree(webp);
  std::vector<Eigen::half> depth(img.rows * img.cols);
  for (size_t i = 0; i < depth.size(); ++i) depth[i] = Eigen::half(1.0f + 0.25f * (i % 8));
  std::vector<char> lz(LZ4_compressBound(depth.size() * 2));
  const int m = LZ4_compress_default(reinterpret_cast<const char*>(depth.data()), lz.data(),
                                     depth.size() * 2, lz.size());
  WriteBlob(file, view + "/depth", std::vector<uint8_t>(lz.begin(), lz.begin() + m));
  {
    const h5::Handle ds = h5::OpenDataset(file, view + "/depth");
    ASSERT_TRUE(h5::WriteIntAttribute(ds.get(), "extents", {img.rows, img.cols}));
  }
  const Eigen::Matrix4d T = CamFromWorld(k);
  std::vector<double> cam{30.0, 31.0, 0.0, 15.5, 11.5};
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) cam.push_back(T(r, c));  // column-major
  for (int r = 0; r < 3; ++r) cam.push_back(T(r, 3));
  if (bad_camera) cam[5] = 3.0;
  ASSERT_TRUE(h5::WriteAll<double>(file, view + "/camera", {17}, cam.data()));
}

TEST(DemonH5, ReadsPairsImagesAndDepth) {
  const fs::path path = TempFile("ok.h5");
  {
    const h5::Handle f = h5::CreateFile(path);
    for (int s = 0; s < 2; ++s)
      for (int v = 0; v < 2; ++v)
        WriteView(f.get(), "sample" + std::to_string(s) + "/frames/t0/v" + std::to_string(v),
                  2 * s + v);
    h5::CreateGroup(f.get(), ".config");  // reserved, skipped
  }
  std::string err;
  const auto pairs = ReadDataset("demon-h5:" + path.string(), &err);
  ASSERT_TRUE(pairs) << err;
  ASSERT_EQ(pairs->size(), 2u);
  const PairRecord& p = (*pairs)[1];
  EXPECT_EQ(p.image0, "sample1/frames/t0/v0");
  EXPECT_DOUBLE_EQ(p.camera0.fy, 31.0);
  EXPECT_DOUBLE_EQ(p.camera1.cx, 15.5);
  // T_0to1 maps a world point from camera 0's frame to camera 1's.
  const Eigen::Vector4d Xw(0.3, -0.4, 5.0, 1.0);
  EXPECT_LT((p.cam1_from_cam0 * (CamFromWorld(2) * Xw) - CamFromWorld(3) * Xw).norm(), 1e-9);
  const auto img = ReadPairImage(p, 1, &err);
  ASSERT_TRUE(img) << err;
  EXPECT_EQ(cv::norm(*img, TestImage(3), cv::NORM_INF), 0.0);  // lossless WebP
  const auto depth = ReadDemonDepth(path, p.image0, &err);
  ASSERT_TRUE(depth) << err;
  EXPECT_EQ(depth->rows, 24);
  EXPECT_FLOAT_EQ(depth->at<float>(0, 3), 1.75f);
}

TEST(DemonH5, BadFilesNameTheSample) {
  std::string err;
  const fs::path text = TempFile("not.h5");
  std::ofstream(text) << "hello\n";
  EXPECT_FALSE(ReadDemonH5(text, &err));
  EXPECT_NE(err.find("not a readable HDF5 file"), std::string::npos) << err;

  const fs::path bad = TempFile("bad.h5");
  {
    const h5::Handle f = h5::CreateFile(bad);
    WriteView(f.get(), "a/frames/t0/v0", 0);
    WriteView(f.get(), "a/frames/t0/v1", 1, /*bad_camera=*/true);
  }
  EXPECT_FALSE(ReadDemonH5(bad, &err));
  EXPECT_NE(err.find("sample 'a' view 1: camera rotation is not a rotation"), std::string::npos)
      << err;

  const fs::path missing = TempFile("missing.h5");
  {
    const h5::Handle f = h5::CreateFile(missing);
    WriteView(f.get(), "a/frames/t0/v0", 0);
  }
  EXPECT_FALSE(ReadDemonH5(missing, &err));
  EXPECT_NE(err.find("sample 'a' view 1: no readable camera"), std::string::npos) << err;
  EXPECT_FALSE(ReadDemonDepth(missing, "a/frames/t0/v1", &err));
}

// A damaged DeMoN file that crashes libhdf5 1.10.8 itself (SIGSEGV in H5Literate on the root
// group; found by the fuzz target, and a 20-line C program on libhdf5 alone crashes the same way):
// one error naming the file, not a crash. The file is the fuzzer's: the sample file with 153 bytes
// inserted, which moves every object off the addresses the superblock gives.
TEST(DemonH5, AFileThatCrashesLibhdf5IsAnErrorNotACrash) {
  const std::string path = std::string(UAFUSION_TEST_DATA) + "/libhdf5_segv_demon.h5";
  const std::string why = DemonH5CrashProblem(path);
  EXPECT_NE(why.find(path + ": damaged HDF5 file (libhdf5 ended reading it: "), std::string::npos)
      << why;
  std::string err;
  EXPECT_FALSE(ReadDataset("demon-h5:" + path, &err).has_value());
  EXPECT_EQ(err, why);
  // A whole file reads in the child as in the parent.
  const fs::path good = TempFile("good.h5");
  {
    const h5::Handle f = h5::CreateFile(good);
    WriteView(f.get(), "a/frames/t0/v0", 0);
    WriteView(f.get(), "a/frames/t0/v1", 1);
  }
  EXPECT_EQ(DemonH5CrashProblem(good), "");
  ASSERT_TRUE(ReadDataset("demon-h5:" + good.string(), &err).has_value()) << err;
}

// A dataset's shape and an extents attribute are the file's word. Found by the fuzz target: a
// claimed 2^40-element image threw std::length_error out of the reader, and [2^20, 2^20] depth
// extents asked for 2 TiB.
TEST(DemonH5, HugeClaimedSizesAreErrors) {
  const fs::path path = TempFile("huge.h5");
  {
    const h5::Handle f = h5::CreateFile(path);
    WriteView(f.get(), "a/frames/t0/v0", 0);
    WriteView(f.get(), "a/frames/t0/v1", 1);
    const h5::Handle view = h5::OpenGroup(f.get(), "a/frames/t0/v1");
    ASSERT_GE(H5Ldelete(view.get(), "image", H5P_DEFAULT), 0);
    const hsize_t dims[1] = {hsize_t(1) << 40}, chunk[1] = {1024};
    const h5::Handle space(H5Screate_simple(1, dims, nullptr), H5Sclose);
    const h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    ASSERT_GE(H5Pset_chunk(dcpl.get(), 1, chunk), 0);
    const h5::Handle ds(H5Dcreate2(view.get(), "image", H5T_NATIVE_INT8, space.get(), H5P_DEFAULT,
                                   dcpl.get(), H5P_DEFAULT),
                        H5Dclose);
    ASSERT_TRUE(ds.valid());
    const h5::Handle depth = h5::OpenDataset(f.get(), "a/frames/t0/v0/depth");
    ASSERT_GE(H5Adelete(depth.get(), "extents"), 0);
    ASSERT_TRUE(
        h5::WriteIntAttribute(depth.get(), "extents", {int64_t(1) << 20, int64_t(1) << 20}));
  }
  std::string err;
  EXPECT_FALSE(ReadDemonH5(path, &err));
  EXPECT_NE(err.find("sample 'a' view 1: no readable image dataset"), std::string::npos) << err;
  EXPECT_FALSE(ReadDemonImage(path, "a/frames/t0/v1", &err));
  EXPECT_FALSE(ReadDemonDepth(path, "a/frames/t0/v0", &err));
  EXPECT_NE(err.find("extents (at most 16383)"), std::string::npos) << err;
}

// The element type is the file's word too. Here a camera stored as 256 MB floats: before the check
// it read as converted garbage (refused later as "not a rotation"); now it is no camera.
TEST(DemonH5, AClaimedHugeElementTypeIsAnErrorNotAnAllocation) {
  const fs::path path = TempFile("huge_type.h5");
  {
    const h5::Handle f = h5::CreateFile(path);
    WriteView(f.get(), "a/frames/t0/v0", 0);
    WriteView(f.get(), "a/frames/t0/v1", 1);
    const h5::Handle view = h5::OpenGroup(f.get(), "a/frames/t0/v1");
    ASSERT_GE(H5Ldelete(view.get(), "camera", H5P_DEFAULT), 0);
    const h5::Handle type(H5Tcopy(H5T_NATIVE_DOUBLE), H5Tclose);
    ASSERT_GE(H5Tset_size(type.get(), size_t(1) << 28), 0);  // never written: the file stays small
    const hsize_t dims[1] = {17};
    const h5::Handle space(H5Screate_simple(1, dims, nullptr), H5Sclose);
    const h5::Handle ds(H5Dcreate2(view.get(), "camera", type.get(), space.get(), H5P_DEFAULT,
                                   H5P_DEFAULT, H5P_DEFAULT),
                        H5Dclose);
    ASSERT_TRUE(ds.valid());
  }
  ASSERT_LT(fs::file_size(path), 1u << 20);
  std::string err;
  EXPECT_FALSE(ReadDemonH5(path, &err));
  EXPECT_NE(err.find("sample 'a' view 1: no readable camera dataset"), std::string::npos) << err;
}

// The fuzz target's file whose damaged camera type made libhdf5 ask for a 4 GB malloc inside
// H5Dread (the release build took 56 s and 4.3 GB before refusing the file): refused at once.
TEST(DemonH5, TheFileThatMadeLibhdf5Allocate4GbIsRefusedWithoutIt) {
  const std::string path = std::string(UAFUSION_TEST_DATA) + "/libhdf5_4gb_malloc_demon.h5";
  rusage before{}, after{};
  getrusage(RUSAGE_SELF, &before);
  std::string err;
  EXPECT_FALSE(ReadDemonH5(path, &err));
  getrusage(RUSAGE_SELF, &after);
  EXPECT_NE(err.find("no readable camera dataset"), std::string::npos) << err;
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 256 * 1024) << "KiB more at the peak";
}

}  // namespace
}  // namespace uafusion
