#include "uafusion/io/scannet_banet.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "uafusion/io/dataset_readers.h"
#include "uafusion/io/pair_images.h"

namespace uafusion {
namespace {

namespace fs = std::filesystem;

Eigen::Matrix4d WorldFromCam(int k) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(0.03 * k, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.topRightCorner<3, 1>() << 0.01 * k, 0.0, 0.02 * k;
  return T;
}

void WriteMatrix(const fs::path& p, const Eigen::Matrix4d& M) {
  std::ofstream out(p);
  out.precision(17);
  for (int r = 0; r < 4; ++r) out << M.row(r) << "\n";
}

// A two-frame SensReader export and a BA-Net list with one pair.
fs::path MakeExport(bool inf_pose) {
  const fs::path root =
      fs::temp_directory_path() /
      ("uafusion_scannet_test_" + std::to_string(getpid()) + (inf_pose ? "i" : ""));
  fs::remove_all(root);
  const fs::path scene = root / "scene0664_00";
  for (const char* d : {"color", "pose", "intrinsic"}) fs::create_directories(scene / d);
  for (int id : {12, 19}) {
    cv::imwrite((scene / "color" / (std::to_string(id) + ".jpg")).string(),
                cv::Mat(968, 1296, CV_8UC3, cv::Scalar(40, 80, 120)));
    Eigen::Matrix4d T = WorldFromCam(id);
    if (inf_pose && id == 19) T(0, 0) = -std::numeric_limits<double>::infinity();
    WriteMatrix(scene / "pose" / (std::to_string(id) + ".txt"), T);
  }
  Eigen::Matrix4d K = Eigen::Matrix4d::Identity();
  K(0, 0) = 577.6;
  K(1, 1) = 578.7;
  K(0, 2) = 318.9;
  K(1, 2) = 242.7;
  WriteMatrix(scene / "intrinsic" / "intrinsic_depth.txt", K);
  std::ofstream list(root / "scannet_test.txt");
  list << "/local-scratch/scannet/scene0664_00/rgb/frame-000012.color.jpg\n"
       << "/local-scratch/scannet/scene0664_00/rgb/frame-000019.color.jpg\n"
       << "/local-scratch/scannet/scene0664_00/depth/frame-000012.depth.png\n"
       << "/local-scratch/scannet/scene0664_00/depth/frame-000019.depth.png";
  return root;
}

TEST(ScannetBanet, PairsFromTheListAndTheExport) {
  const fs::path root = MakeExport(false);
  std::string err;
  const auto pairs = ReadDataset(
      "scannet-banet:" + (root / "scannet_test.txt").string() + ",root=" + root.string(), &err);
  ASSERT_TRUE(pairs) << err;
  ASSERT_EQ(pairs->size(), 1u);
  const PairRecord& p = pairs->front();
  EXPECT_DOUBLE_EQ(p.camera0.fx, 577.6);
  // T_0to1 = inv(c2w_1) c2w_0 maps camera-0 coordinates to camera-1 coordinates.
  const Eigen::Vector4d Xw(0.3, -0.4, 5.0, 1.0);
  EXPECT_LT((p.cam1_from_cam0 * (WorldFromCam(12).inverse() * Xw) - WorldFromCam(19).inverse() * Xw)
                .norm(),
            1e-9);
  const auto img = ReadPairImage(p, 0, &err);
  ASSERT_TRUE(img) << err;
  EXPECT_EQ(img->cols, 640);  // resized to the depth intrinsics' size
  EXPECT_EQ(img->rows, 480);
}

TEST(ScannetBanet, BadInputSaysWhere) {
  std::string err;
  const fs::path root = MakeExport(true);
  ScannetBanetOptions o;
  o.root = root.string();
  EXPECT_FALSE(ReadScannetBanet((root / "scannet_test.txt").string(), o, &err));
  EXPECT_NE(err.find("19.txt: has inf or nan"), std::string::npos) << err;
  std::ofstream(root / "short.txt") << "a\nb\nc\n";
  EXPECT_FALSE(ReadScannetBanet((root / "short.txt").string(), o, &err));
  EXPECT_NE(err.find("3 lines, not a multiple of 4"), std::string::npos) << err;
  // Found by the fuzz target: a frame id beyond an int threw out of std::stoi; a line of a
  // hundred thousand characters went into libstdc++'s recursive regex; a zero focal length and a
  // token with a NUL inside ("0" then garbage, which strtod stopped at) were accepted.
  const fs::path good = MakeExport(false);
  o.root = good.string();
  const std::string f12 = "/s/scene0664_00/rgb/frame-000012.color.jpg\n";
  std::ofstream(good / "bigid.txt") << f12 << "/s/scene0664_00/rgb/frame-999999999999.color.jpg\n"
                                    << "d0\nd1\n";
  EXPECT_FALSE(ReadScannetBanet((good / "bigid.txt").string(), o, &err));
  EXPECT_NE(err.find("bigid.txt:1: expected two"), std::string::npos) << err;
  std::ofstream(good / "long.txt") << f12 << std::string(100000, 'x') << "\nd0\nd1\n";
  EXPECT_FALSE(ReadScannetBanet((good / "long.txt").string(), o, &err));
  EXPECT_NE(err.find("long.txt:1: expected two"), std::string::npos) << err;
  const fs::path intrinsic = good / "scene0664_00" / "intrinsic" / "intrinsic_depth.txt";
  WriteMatrix(intrinsic, Eigen::Matrix4d::Zero());
  EXPECT_FALSE(ReadScannetBanet((good / "scannet_test.txt").string(), o, &err));
  EXPECT_NE(err.find("intrinsic_depth.txt: needs focal lengths"), std::string::npos) << err;
  std::ofstream(intrinsic, std::ios::binary)
      << "577 0 318 0 0 578 242 0 0 0 1 0 0 0 0 " << std::string("1\0junk", 6) << "\n";
  EXPECT_FALSE(ReadScannetBanet((good / "scannet_test.txt").string(), o, &err));
  EXPECT_NE(err.find("not a 4x4 matrix"), std::string::npos) << err;
  o.root = "/nonexistent";
  EXPECT_FALSE(ReadScannetBanet((root / "scannet_test.txt").string(), o, &err));
  EXPECT_NE(err.find("give ,root=DIR"), std::string::npos) << err;
}

}  // namespace
}  // namespace uafusion
