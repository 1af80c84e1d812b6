#include "uafusion/io/pair_images.h"

#include <Eigen/SVD>
#include <opencv2/imgproc.hpp>

#include "uafusion/features/image_loading.h"
#include "uafusion/io/demon_h5.h"

namespace uafusion {

std::optional<cv::Mat> ReadPairImage(const PairRecord& r, int view, std::string* error) {
  const std::string& name = view ? r.image1 : r.image0;
  std::optional<cv::Mat> img =
      r.container.empty() ? ReadImage(name, error) : ReadDemonImage(r.container, name, error);
  if (img && r.resize_width > 0 && r.resize_height > 0 &&
      (img->cols != r.resize_width || img->rows != r.resize_height))
    cv::resize(*img, *img, cv::Size(r.resize_width, r.resize_height), 0, 0, cv::INTER_AREA);
  return img;
}

RelativePose GroundTruthPose(const PairRecord& r) {
  const RelativePose raw = RotatePoseInplane(r.cam1_from_cam0, r.rot0, r.rot1);
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(raw.R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const double n = raw.t.norm();
  return RelativePose{svd.matrixU() * svd.matrixV().transpose(),
                      n > 0 ? Eigen::Vector3d(raw.t / n) : raw.t};
}

}  // namespace uafusion
