#include "uafusion/features/image_loading.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "uafusion/features/image_file_check.h"

namespace uafusion {
namespace {

// The camera returned with a rotated image projects the rotated camera frame onto the pixel
// where the content actually moved, for each quarter turn.
TEST(ImageLoading, RotationKeepsCameraAndImageConsistent) {
  const Camera cam{500, 480, 300.5, 220.25};
  const int w = 640, h = 480;
  const Eigen::Vector3d X(0.3, -0.2, 4.0);
  const Eigen::Vector2d px = cam.Project(X);
  cv::Mat img(h, w, CV_8UC1, cv::Scalar(0));
  img.at<uchar>(static_cast<int>(std::lround(px.y())), static_cast<int>(std::lround(px.x()))) = 255;
  for (int rot = 0; rot < 4; ++rot) {
    const PreparedImage p = PrepareImage(img, cam, rot, 0);
    cv::Point where;
    cv::minMaxLoc(p.image, nullptr, nullptr, nullptr, &where);
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    const RelativePose rp = RotatePoseInplane(T, 0, rot);  // camera frame -> rotated camera frame
    const Eigen::Vector2d q = p.camera.Project(rp.R * X);
    EXPECT_NEAR(q.x(), where.x, 0.51) << "rot " << rot;
    EXPECT_NEAR(q.y(), where.y, 0.51) << "rot " << rot;
  }
}

TEST(ImageLoading, ResizeScalesIntrinsics) {
  const Camera cam{500, 500, 319.5, 239.5};
  const cv::Mat img(480, 640, CV_8UC3, cv::Scalar(1, 2, 3));
  const PreparedImage p = PrepareImage(img, cam, 0, 320);
  EXPECT_EQ(p.image.cols, 320);
  EXPECT_EQ(p.image.rows, 240);
  EXPECT_DOUBLE_EQ(p.camera.fx, 250);
  EXPECT_DOUBLE_EQ(p.camera.cx, 159.5);
  const PreparedImage same = PrepareImage(img, cam, 0, 1000);
  EXPECT_EQ(same.image.cols, 640);
}

TEST(ImageLoading, MissingAndCorruptFilesAreErrors) {
  std::string err;
  EXPECT_FALSE(ReadImage("/nonexistent/x.png", &err).has_value());
  EXPECT_NE(err.find("not found"), std::string::npos);
  const auto path = std::filesystem::temp_directory_path() / "uafusion_corrupt.png";
  std::ofstream(path) << "\x89PNG garbage";
  EXPECT_FALSE(ReadImage(path.string(), &err).has_value());
  EXPECT_NE(err.find("cannot decode"), std::string::npos);
}

std::string Encode(const std::string& ext, const cv::Mat& img) {
  std::vector<uchar> buf;
  EXPECT_TRUE(cv::imencode(ext, img, buf));
  return std::string(buf.begin(), buf.end());
}

// A whole PNG or JPEG passes; cut short or with a flipped bit, it is named before any decoder
// sees it (libpng printed its own line, and libjpeg decoded a cut JPEG into a partly grey image).
TEST(ImageFileCheck, TruncatedAndDamagedFilesAreNamed) {
  cv::Mat img(48, 64, CV_8UC3);
  cv::randu(img, 0, 255);
  const std::string png = Encode(".png", img), jpg = Encode(".jpg", img);
  EXPECT_EQ(ImageBytesProblem(png), "");
  EXPECT_EQ(ImageBytesProblem(jpg), "");
  EXPECT_EQ(ImageBytesProblem(jpg + "appended by a camera"), "");
  EXPECT_EQ(ImageBytesProblem("BM not checked"), "");
  EXPECT_NE(ImageBytesProblem(png.substr(0, png.size() / 2)).find("truncated PNG"),
            std::string::npos);
  EXPECT_NE(ImageBytesProblem(png.substr(0, png.size() - 12)).find("no IEND"), std::string::npos);
  std::string flipped = png;
  flipped[png.size() / 2] ^= 0x10;
  EXPECT_NE(ImageBytesProblem(flipped).find("fails its CRC"), std::string::npos);
  EXPECT_NE(ImageBytesProblem(jpg.substr(0, jpg.size() / 2)).find("truncated JPEG"),
            std::string::npos);
  EXPECT_NE(ImageBytesProblem(jpg.substr(0, 40)).find("truncated JPEG"), std::string::npos);
  // Whole segments, damaged entropy data: half the scan cut out of its middle, the end-of-image
  // marker kept (libjpeg printed "Corrupt JPEG data: premature end of data segment" and decoded).
  const size_t scan = jpg.find("\xFF\xDA"), eoi = jpg.rfind("\xFF\xD9");
  ASSERT_LT(scan + 64, eoi);
  const size_t cut_from = scan + (eoi - scan) / 4, cut_to = scan + 3 * (eoi - scan) / 4;
  const std::string damaged = jpg.substr(0, cut_from) + jpg.substr(cut_to);
  EXPECT_NE(ImageBytesProblem(damaged).find("damaged JPEG (Corrupt JPEG data"), std::string::npos)
      << ImageBytesProblem(damaged);
  // The CLI's one-line error for these is in Cli.BadInputGetsOneLineAndNonZeroExit.
  const auto path = std::filesystem::temp_directory_path() / "uafusion_truncated.png";
  std::ofstream(path, std::ios::binary) << png.substr(0, png.size() / 2);
  std::string err;
  EXPECT_FALSE(ReadImage(path.string(), &err).has_value());
  EXPECT_NE(err.find("truncated PNG"), std::string::npos) << err;
}

// The size from the header alone: a PNG's IHDR, a JPEG's frame header (also cut just after its
// start-of-scan header, before the image data), and nothing for another format or a header cut
// short.
TEST(ImageFileCheck, DimensionsComeFromTheHeaderAlone) {
  cv::Mat img(48, 64, CV_8UC3);
  cv::randu(img, 0, 255);
  const std::string png = Encode(".png", img), jpg = Encode(".jpg", img);
  for (const std::string& head :
       {png, png.substr(0, 24), jpg, jpg.substr(0, jpg.find("\xFF\xDA") + 16)}) {
    const std::optional<ImageDimensions> d = ImageDimensionsFromHeader(head);
    ASSERT_TRUE(d.has_value()) << head.size() << " bytes";
    EXPECT_EQ(d->width, 64);
    EXPECT_EQ(d->height, 48);
  }
  EXPECT_FALSE(ImageDimensionsFromHeader(png.substr(0, 20)).has_value());
  EXPECT_FALSE(ImageDimensionsFromHeader(jpg.substr(0, 40)).has_value());
  EXPECT_FALSE(ImageDimensionsFromHeader("BM a bitmap").has_value());
  EXPECT_FALSE(ImageDimensionsFromHeader("").has_value());
  const auto path = std::filesystem::temp_directory_path() / "uafusion_size.jpg";
  std::ofstream(path, std::ios::binary) << jpg;
  EXPECT_EQ(ReadImageSize(path.string()), std::optional<cv::Size>(cv::Size(64, 48)));
  EXPECT_FALSE(ReadImageSize((path.parent_path() / "uafusion_no_such.png").string()).has_value());
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace uafusion
