// Pinhole intrinsics in OpenCV's convention: u = fx * x / z + cx, v = fy * y / z + cy, with
// pixel centres at integer coordinates (the pixel (0, 0) covers [-0.5, 0.5]^2).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

namespace uafusion {

struct Camera {
  double fx = 0.0;  // focal length along x, pixels
  double fy = 0.0;  // focal length along y, pixels
  double cx = 0.0;  // principal point x, pixels
  double cy = 0.0;  // principal point y, pixels

  // True when both focal lengths lie in [kMinFocalPx, kMaxFocalPx] and the principal point within
  // +-kMaxPrincipalPx: wider than any real camera, narrow enough that K^-1 stays finite.
  bool IsValid() const;
  static constexpr double kMinFocalPx = 1e-3;
  static constexpr double kMaxFocalPx = 1e8;
  static constexpr double kMaxPrincipalPx = 1e8;
  // Throws std::invalid_argument naming the bad field.
  void Check() const;

  Eigen::Matrix3d K() const;
  static std::optional<Camera> FromK(const Eigen::Matrix3d& K);
  // Parses "fx,fy,cx,cy"; nullopt on a malformed string (the focal lengths are not checked).
  static std::optional<Camera> Parse(const std::string& text);

  // Pixel -> normalized image coordinates (x/z, y/z), and back.
  Eigen::Vector2d Normalize(const Eigen::Vector2d& px) const;
  Eigen::Vector2d Project(const Eigen::Vector3d& X) const;
  // The intrinsics of the same camera after the image is resized by `scale` (new = old * scale),
  // with pixel centres kept consistent.
  Camera Scaled(double scale) const;
  double MeanFocal() const { return 0.5 * (fx + fy); }
};

}  // namespace uafusion
