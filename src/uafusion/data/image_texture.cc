#include "uafusion/data/image_texture.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace uafusion {

std::optional<std::shared_ptr<const std::vector<cv::Mat>>> LoadImageTextures(const std::string& dir,
                                                                             int max_side,
                                                                             std::string* error) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    *error = dir + ": not a folder";
    return std::nullopt;
  }
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (e.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" ||
                                ext == ".tif" || ext == ".tiff" || ext == ".webp"))
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    *error = dir + ": no image files (png, jpg, bmp, tif, webp)";
    return std::nullopt;
  }
  auto images = std::make_shared<std::vector<cv::Mat>>();
  for (const fs::path& f : files) {
    cv::Mat bgr = cv::imread(f.string(), cv::IMREAD_COLOR);
    if (bgr.empty() || bgr.cols < 8 || bgr.rows < 8) {
      *error = f.string() + ": not a decodable image of at least 8x8 pixels";
      return std::nullopt;
    }
    const double s = static_cast<double>(max_side) / std::max(bgr.cols, bgr.rows);
    if (max_side > 0 && s < 1.0) cv::resize(bgr, bgr, cv::Size(), s, s, cv::INTER_AREA);
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    cv::Mat f32;
    rgb.convertTo(f32, CV_32FC3, 1.0 / 255.0);
    images->push_back(f32);
  }
  return std::shared_ptr<const std::vector<cv::Mat>>(std::move(images));
}

Eigen::Vector3d SampleImageTexture(const cv::Mat& image, const SurfaceTexture& tex, double u,
                                   double v) {
  const int w = image.cols, h = image.rows;
  // Tile coordinates in pixels, wrapped; the pixel centres sit at integer + 0.5.
  double x = (u * tex.scale - std::floor(u * tex.scale)) * w - 0.5;
  double y = (v * tex.scale - std::floor(v * tex.scale)) * h - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const double a = x - fx, b = y - fy;
  auto at = [&](int i, int j) {
    const cv::Vec3f& p = image.at<cv::Vec3f>(((j % h) + h) % h, ((i % w) + w) % w);
    return Eigen::Vector3d(p[0], p[1], p[2]);
  };
  const int i = static_cast<int>(fx), j = static_cast<int>(fy);
  const Eigen::Vector3d c = (1 - b) * ((1 - a) * at(i, j) + a * at(i + 1, j)) +
                            b * ((1 - a) * at(i, j + 1) + a * at(i + 1, j + 1));
  return Eigen::Vector3d::Constant(0.5) + tex.richness * (c - Eigen::Vector3d::Constant(0.5));
}

}  // namespace uafusion
