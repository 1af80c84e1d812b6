// Image reading and the geometric changes applied before matching: an in-plane rotation by a
// multiple of 90 degrees (the pairs file's rot0/rot1, as in SuperGlue's evaluation) and a resize
// to a maximum side. Each returns the camera that matches the changed image.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

// nullopt with *error when the file is missing or not a decodable image.
std::optional<cv::Mat> ReadImage(const std::string& path, std::string* error);

// A PNG's or JPEG's size from its header (the file's first 256 KiB, where EXIF and other segments
// before a JPEG's frame header fit), without decoding it; nullopt for a missing file, another
// format, or a header past that. As stored: an EXIF orientation that ReadImage applies may swap
// the two, which leaves the pixel count as it is.
std::optional<cv::Size> ReadImageSize(const std::string& path);

struct PreparedImage {
  cv::Mat image;
  Camera camera;
  double scale = 1.0;  // new pixels per original pixel
};

// Rotates counter-clockwise by rot * 90 degrees (numpy.rot90), then resizes so that the longer
// side is at most max_side (0: never resize). Throws on an invalid camera.
PreparedImage PrepareImage(const cv::Mat& image, const Camera& camera, int rot, int max_side);

// The factor PrepareImage resizes an image of `size` by (a quarter turn changes nothing): below 1
// where its longer side exceeds max_side, else 1 (and with max_side 0).
double ResizeScale(const cv::Size& size, int max_side);

// The ground truth after both images are rotated in-plane (SuperGlue's rotate_pose_inplane).
RelativePose RotatePoseInplane(const Eigen::Matrix4d& cam1_from_cam0, int rot0, int rot1);

}  // namespace uafusion
