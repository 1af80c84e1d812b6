#include "uafusion/geometry/camera.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace uafusion {

bool Camera::IsValid() const {
  auto focal_ok = [](double f) { return f >= kMinFocalPx && f <= kMaxFocalPx; };
  auto centre_ok = [](double c) { return std::abs(c) <= kMaxPrincipalPx; };
  return focal_ok(fx) && focal_ok(fy) && centre_ok(cx) && centre_ok(cy);  // false on NaN too
}

void Camera::Check() const {
  if (!(std::isfinite(fx) && fx > 0.0)) throw std::invalid_argument("Camera: fx must be > 0");
  if (!(std::isfinite(fy) && fy > 0.0)) throw std::invalid_argument("Camera: fy must be > 0");
  if (!std::isfinite(cx) || !std::isfinite(cy))
    throw std::invalid_argument("Camera: principal point must be finite");
}

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d K;
  K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return K;
}

std::optional<Camera> Camera::FromK(const Eigen::Matrix3d& K) {
  if (std::abs(K(0, 1)) > 1e-9 * std::abs(K(0, 0)) || K(1, 0) != 0 || K(2, 0) != 0 ||
      K(2, 1) != 0 || std::abs(K(2, 2) - 1.0) > 1e-9)
    return std::nullopt;  // skew or a non-calibration matrix
  return Camera{K(0, 0), K(1, 1), K(0, 2), K(1, 2)};
}

std::optional<Camera> Camera::Parse(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (item.find_first_not_of(" \t", used) != std::string::npos) return std::nullopt;
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }
  if (v.size() != 4) return std::nullopt;
  return Camera{v[0], v[1], v[2], v[3]};
}

Eigen::Vector2d Camera::Normalize(const Eigen::Vector2d& px) const {
  return {(px.x() - cx) / fx, (px.y() - cy) / fy};
}

Eigen::Vector2d Camera::Project(const Eigen::Vector3d& X) const {
  return {fx * X.x() / X.z() + cx, fy * X.y() / X.z() + cy};
}

Camera Camera::Scaled(double scale) const {
  // Pixel centres at integers: the image edge -0.5 maps to -0.5, so u' = s (u + 0.5) - 0.5.
  return {fx * scale, fy * scale, (cx + 0.5) * scale - 0.5, (cy + 0.5) * scale - 0.5};
}

}  // namespace uafusion
