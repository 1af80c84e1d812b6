#include "uafusion/pipeline/image_pair_solver.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "uafusion/features/image_loading.h"
#include "uafusion/util/timer.h"

namespace uafusion {

void ImagePairOptions::Check() const {
  if (max_side < 0) throw std::invalid_argument("ImagePairOptions: max_side < 0");
  sift.Check();
  geometric.Check();
}

namespace {

// Maps a pixel of the original image through the rotation and resize of PrepareImage.
Eigen::Vector2d MapPixel(const Eigen::Vector2d& p, int w, int h, int rot, double sx, double sy) {
  Eigen::Vector2d q = p;
  switch (((rot % 4) + 4) % 4) {
    case 1:
      q = {p.y(), w - 1 - p.x()};
      break;
    case 2:
      q = {w - 1 - p.x(), h - 1 - p.y()};
      break;
    case 3:
      q = {h - 1 - p.y(), p.x()};
      break;
    default:
      break;
  }
  return {(q.x() + 0.5) * sx - 0.5, (q.y() + 0.5) * sy - 0.5};
}

// The size PrepareImage gives an image of `size` (a quarter turn swaps its sides, which changes no
// working set).
cv::Size PreparedSize(const cv::Size& size, int max_side) {
  const double scale = ResizeScale(size, max_side);
  return {cvRound(size.width * scale), cvRound(size.height * scale)};
}

}  // namespace

void StartPrefaultForImageSizes(const cv::Size& size0, const cv::Size& size1,
                                const ImagePairOptions& options) {
  StartPrefaultHeapForSift(PreparedSize(size0, options.max_side),
                           PreparedSize(size1, options.max_side));
}

ImagePairResult SolveImagePair(const cv::Mat& image0, const cv::Mat& image1, const Camera& camera0,
                               const Camera& camera1, const ImagePairOptions& options,
                               const Correspondences* imported, int rot0, int rot1) {
  options.Check();
  const Timer timer;
  const PreparedImage p0 = PrepareImage(image0, camera0, rot0, options.max_side);
  const PreparedImage p1 = PrepareImage(image1, camera1, rot1, options.max_side);
  ImagePairResult out;
  out.camera0 = p0.camera;
  out.camera1 = p1.camera;
  out.image0 = p0.image;
  out.image1 = p1.image;
  if (imported) {
    const bool odd0 = rot0 % 2 != 0, odd1 = rot1 % 2 != 0;
    const double sx0 = double(p0.image.cols) / (odd0 ? image0.rows : image0.cols);
    const double sy0 = double(p0.image.rows) / (odd0 ? image0.cols : image0.rows);
    const double sx1 = double(p1.image.cols) / (odd1 ? image1.rows : image1.cols);
    const double sy1 = double(p1.image.rows) / (odd1 ? image1.cols : image1.rows);
    for (size_t i = 0; i < imported->size(); ++i)
      out.matches.Add(MapPixel(imported->x0[i], image0.cols, image0.rows, rot0, sx0, sy0),
                      MapPixel(imported->x1[i], image1.cols, image1.rows, rot1, sx1, sy1),
                      imported->score.empty() ? 1.0 : imported->score[i]);
  } else {
    // In the CLI the first pair's pyramid then lands on memory mapped ahead, on the other thread
    // as SIFT goes (or by StartPrefaultForImageSizes' mapping, which covers it).
    StartPrefaultHeapForSift(p0.image.size(), p1.image.size());
    const SiftMatchResult sift = MatchSift(p0.image, p1.image, options.sift);
    out.matches = sift.matches;
    out.num_keypoints0 = sift.num_keypoints0;
    out.num_keypoints1 = sift.num_keypoints1;
  }
  out.match_ms = timer.ElapsedMs();
  if (imported) out.threshold_scale = std::sqrt(p0.scale * p1.scale);
  out.geometric =
      EstimateGeometricPose(out.matches, out.camera0, out.camera1,
                            WithPixelThresholdsScaled(options.geometric, out.threshold_scale));
  return out;
}

}  // namespace uafusion
