#include "uafusion/io/dataset_readers.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>

namespace uafusion {
namespace {

namespace fs = std::filesystem;

fs::path Dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / "uafusion_dataset_test" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A camera-to-world pose of frame k on a smooth trajectory.
Eigen::Matrix4d WorldFromCam(int k) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = (Eigen::AngleAxisd(0.05 * k, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.02 * k, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  T.topRightCorner<3, 1>() << 0.1 * k, -0.02 * k, 0.3 * k;
  return T;
}

// T_0to1 must map a world point's camera-0 coordinates to its camera-1 coordinates.
void ExpectMapsPoints(const Eigen::Matrix4d& cam1_from_cam0, const Eigen::Matrix4d& world_from_cam0,
                      const Eigen::Matrix4d& world_from_cam1) {
  const Eigen::Vector4d Xw(0.3, -0.4, 5.0, 1.0);
  const Eigen::Vector4d x0 = world_from_cam0.inverse() * Xw, x1 = world_from_cam1.inverse() * Xw;
  EXPECT_LT((cam1_from_cam0 * x0 - x1).norm(), 1e-6);
}

TEST(DatasetReaders, TumPairsAtAGapWithTimestampAssociation) {
  const fs::path d = Dir("rgbd_dataset_freiburg1_xyz");
  std::ofstream rgb(d / "rgb.txt"), gt(d / "groundtruth.txt");
  rgb << "# timestamp filename\n";
  gt << "# timestamp tx ty tz qx qy qz qw\n";
  for (int k = 0; k < 6; ++k) {
    rgb << 100.0 + 0.1 * k << " rgb/" << k << ".png\n";
    const Eigen::Matrix4d T = WorldFromCam(k);
    const Eigen::Quaterniond q(Eigen::Matrix3d(T.topLeftCorner<3, 3>()));
    gt.precision(12);
    gt << 100.0 + 0.1 * k + 0.004 << " " << T(0, 3) << " " << T(1, 3) << " " << T(2, 3) << " "
       << q.x() << " " << q.y() << " " << q.z() << " " << q.w() << "\n";
  }
  rgb.close();
  gt.close();
  std::string err;
  const auto pairs = ReadDataset("tum:" + d.string() + ",gap=2,stride=3", &err);
  ASSERT_TRUE(pairs.has_value()) << err;
  ASSERT_EQ(pairs->size(), 2u);                       // frames (0, 2) and (3, 5)
  EXPECT_NEAR((*pairs)[0].camera0.fx, 517.3, 1e-12);  // freiburg1 from the folder name
  EXPECT_EQ(fs::path((*pairs)[1].image1).filename(), "5.png");
  ExpectMapsPoints((*pairs)[0].cam1_from_cam0, WorldFromCam(0), WorldFromCam(2));
  ExpectMapsPoints((*pairs)[1].cam1_from_cam0, WorldFromCam(3), WorldFromCam(5));

  // An image without a ground-truth pose nearby names the file and the line.
  std::ofstream(d / "rgb.txt", std::ios::app) << "200.0 rgb/late.png\n";
  EXPECT_FALSE(ReadDataset("tum:" + d.string(), &err).has_value());
  EXPECT_NE(err.find("rgb.txt:8: no groundtruth.txt entry"), std::string::npos) << err;
  // A quaternion that is not a rotation.
  std::ofstream(d / "groundtruth.txt", std::ios::app) << "300.0 0 0 0 0 0 0 2\n";
  EXPECT_FALSE(ReadDataset("tum:" + d.string(), &err).has_value());
  EXPECT_NE(err.find("groundtruth.txt:8: quaternion is not a rotation"), std::string::npos) << err;
  // A folder that does not say which camera needs K.
  EXPECT_FALSE(ReadDataset("tum:/tmp/somewhere", &err).has_value());
  EXPECT_NE(err.find("K=fx:fy:cx:cy"), std::string::npos) << err;
}

TEST(DatasetReaders, KittiCalibAndPoses) {
  const fs::path d = Dir("kitti/sequences/00");
  std::ofstream(d / "calib.txt")
      << "P0: 718.856 0 607.1928 0 0 718.856 185.2157 0 0 0 1 0\n"
         "P1: 718.856 0 607.1928 -386.1448 0 718.856 185.2157 0 0 0 1 0\n";
  fs::create_directories(d.parent_path().parent_path() / "poses");
  {
    std::ofstream poses(d.parent_path().parent_path() / "poses" / "00.txt");
    poses.precision(12);
    for (int k = 0; k < 4; ++k) {
      const Eigen::Matrix4d T = WorldFromCam(k);
      for (int i = 0; i < 12; ++i) poses << T(i / 4, i % 4) << (i == 11 ? "\n" : " ");
    }
  }
  std::string err;
  const auto pairs = ReadDataset("kitti:" + d.string() + ",gap=3", &err);
  ASSERT_TRUE(pairs.has_value()) << err;
  ASSERT_EQ(pairs->size(), 1u);
  EXPECT_DOUBLE_EQ((*pairs)[0].camera0.cy, 185.2157);
  EXPECT_EQ(fs::path((*pairs)[0].image1).filename(), "000003.png");
  ExpectMapsPoints((*pairs)[0].cam1_from_cam0, WorldFromCam(0), WorldFromCam(3));
  std::ofstream(d / "poses.txt") << "1 0 0 0 0 1 0 0 0 0 1 0\n2 0 0 0 0 1 0 0 0 0 1 0\n";
  EXPECT_FALSE(ReadDataset("kitti:" + d.string(), &err).has_value());
  EXPECT_NE(err.find("poses.txt:2: pose rotation is not a rotation"), std::string::npos) << err;
  // Finite world poses whose relative translation overflows (found by the fuzz target's
  // invariant: the record's T_0to1 came out with inf). Every reader's records now pass the pairs
  // file's own check (PairRecordProblem).
  std::ofstream(d / "poses.txt") << "1 0 0 1e308 0 1 0 0 0 0 1 0\n1 0 0 -1e308 0 1 0 0 0 0 1 0\n";
  EXPECT_FALSE(ReadDataset("kitti:" + d.string(), &err).has_value());
  EXPECT_NE(err.find("record 1: T_0to1 translation is out of range"), std::string::npos) << err;
}

TEST(DatasetReaders, ColmapCovisibilityAndPixelConvention) {
  const fs::path root = Dir("colmap");
  const fs::path model = root / "sparse" / "0";
  fs::create_directories(model);
  std::ofstream(model / "cameras.txt") << "# Camera list\n1 PINHOLE 640 480 500 510 320.5 240.5\n2 "
                                          "SIMPLE_RADIAL 640 480 400 320 240 0\n";
  {
    std::ofstream im(model / "images.txt");
    im.precision(12);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Matrix4d cw = WorldFromCam(k).inverse();
      const Eigen::Quaterniond q(Eigen::Matrix3d(cw.topLeftCorner<3, 3>()));
      im << k + 1 << " " << q.w() << " " << q.x() << " " << q.y() << " " << q.z() << " " << cw(0, 3)
         << " " << cw(1, 3) << " " << cw(2, 3) << " " << (k == 2 ? 2 : 1) << " img" << k
         << ".jpg\n";
      // Images 0 and 1 share 3 points, image 2 shares 1 with each.
      if (k == 0) im << "1 1 10 2 2 11 3 3 12 4 4 13\n";
      if (k == 1) im << "1 1 10 2 2 11 3 3 12 5 5 -1\n";
      if (k == 2) im << "1 1 13\n";
    }
  }
  std::string err;
  const auto pairs = ReadDataset("colmap:" + model.string() + ",min_covisible=2", &err);
  ASSERT_TRUE(pairs.has_value()) << err;
  ASSERT_EQ(pairs->size(), 1u);
  EXPECT_DOUBLE_EQ((*pairs)[0].camera0.cx, 320.0);  // (0.5, 0.5) centre -> OpenCV's (0, 0)
  EXPECT_EQ((*pairs)[0].image0, (root / "images" / "img0.jpg").string());
  ExpectMapsPoints((*pairs)[0].cam1_from_cam0, WorldFromCam(0), WorldFromCam(1));
  const auto all = ReadDataset("colmap:" + model.string() + ",min_covisible=1", &err);
  ASSERT_TRUE(all.has_value()) << err;
  EXPECT_EQ(all->size(), 2u);
  std::ofstream(model / "cameras.txt") << "1 OPENCV 640 480 500 500 320 240 0.1 0 0 0\n";
  EXPECT_FALSE(ReadDataset("colmap:" + model.string(), &err).has_value());
  EXPECT_NE(err.find("cameras.txt:1: camera model OPENCV"), std::string::npos) << err;
}

TEST(DatasetReaders, BadSpecs) {
  std::string err;
  EXPECT_FALSE(ReadDataset("nothing", &err).has_value());
  EXPECT_NE(err.find("KIND:PATH"), std::string::npos);
  EXPECT_FALSE(ReadDataset("hdf5:/x", &err).has_value());
  EXPECT_NE(err.find("unknown kind"), std::string::npos);
  EXPECT_FALSE(ReadDataset("tum:/x,gap=abc", &err).has_value());
  EXPECT_FALSE(ReadDataset("kitti:/x,colour=1", &err).has_value());
  EXPECT_NE(err.find("unknown option colour"), std::string::npos);
  EXPECT_FALSE(ReadDataset("kitti:/nonexistent", &err).has_value());
  EXPECT_NE(err.find("cannot open /nonexistent/calib.txt"), std::string::npos) << err;
}

}  // namespace
}  // namespace uafusion
