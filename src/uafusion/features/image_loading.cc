#include "uafusion/features/image_loading.h"

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "uafusion/features/image_file_check.h"

namespace uafusion {

std::optional<cv::Size> ReadImageSize(const std::string& path) {
  constexpr size_t kHeadBytes = 256 << 10;
  std::string head(kHeadBytes, '\0');
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  const std::optional<ImageDimensions> d = ImageDimensionsFromHeader(head);
  if (!d) return std::nullopt;
  return cv::Size(d->width, d->height);
}

std::optional<cv::Mat> ReadImage(const std::string& path, std::string* error) {
  if (!std::filesystem::is_regular_file(path)) {
    if (error) *error = "image not found: " + path;
    return std::nullopt;
  }
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  if (const std::string why = ImageBytesProblem(bytes); !why.empty()) {
    if (error) *error = "cannot decode image: " + path + ": " + why;
    return std::nullopt;
  }
  cv::Mat img;
  try {
    img = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
  }
  if (img.empty()) {
    if (error) *error = "cannot decode image: " + path;
    return std::nullopt;
  }
  return img;
}

double ResizeScale(const cv::Size& size, int max_side) {
  const int side = std::max(size.width, size.height);
  return max_side > 0 && side > max_side ? static_cast<double>(max_side) / side : 1.0;
}

PreparedImage PrepareImage(const cv::Mat& image, const Camera& camera, int rot, int max_side) {
  camera.Check();
  PreparedImage out;
  const int w = image.cols, h = image.rows;
  rot = ((rot % 4) + 4) % 4;
  Camera c = camera;
  switch (rot) {
    case 0:
      out.image = image;
      break;
    case 1:  // x' = y, y' = w - 1 - x
      cv::rotate(image, out.image, cv::ROTATE_90_COUNTERCLOCKWISE);
      c = {camera.fy, camera.fx, camera.cy, w - 1 - camera.cx};
      break;
    case 2:
      cv::rotate(image, out.image, cv::ROTATE_180);
      c = {camera.fx, camera.fy, w - 1 - camera.cx, h - 1 - camera.cy};
      break;
    case 3:  // x' = h - 1 - y, y' = x
      cv::rotate(image, out.image, cv::ROTATE_90_CLOCKWISE);
      c = {camera.fy, camera.fx, h - 1 - camera.cy, camera.cx};
      break;
  }
  out.scale = ResizeScale(out.image.size(), max_side);
  if (out.scale < 1.0) {
    cv::Mat small;
    cv::resize(out.image, small, cv::Size(), out.scale, out.scale, cv::INTER_AREA);
    // The realized scale per axis can differ from the requested one by rounding of the size.
    const double sx = static_cast<double>(small.cols) / out.image.cols;
    const double sy = static_cast<double>(small.rows) / out.image.rows;
    c = {c.fx * sx, c.fy * sy, (c.cx + 0.5) * sx - 0.5, (c.cy + 0.5) * sy - 0.5};
    out.image = small;
  }
  out.camera = c;
  return out;
}

RelativePose RotatePoseInplane(const Eigen::Matrix4d& cam1_from_cam0, int rot0, int rot1) {
  // The image rotated counter-clockwise by k * 90 degrees is a camera rotated about z.
  auto Rz = [](int rot) {
    static const double deg[4] = {0, 270, 180, 90};
    const double a = deg[((rot % 4) + 4) % 4] * M_PI / 180.0;
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return T;
  };
  const Eigen::Matrix4d T = Rz(rot1) * cam1_from_cam0 * Rz(rot0).inverse();
  RelativePose p;
  p.R = T.topLeftCorner<3, 3>();
  p.t = T.topRightCorner<3, 1>();
  return p;
}

}  // namespace uafusion
