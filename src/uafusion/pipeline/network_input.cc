#include "uafusion/pipeline/network_input.h"

#include <opencv2/imgproc.hpp>

#include "uafusion/features/image_loading.h"

namespace uafusion {

namespace {

// The image and K after rot quarter turns, then resized to size (pixel centres kept).
void ToNetwork(const cv::Mat& bgr, const Camera& camera, int rot, const cv::Size& size,
               cv::Mat* rgb, Camera* net_camera) {
  const PreparedImage r = PrepareImage(bgr, camera, rot, 0);
  const double sx = static_cast<double>(size.width) / r.image.cols,
               sy = static_cast<double>(size.height) / r.image.rows;
  cv::Mat small;
  cv::resize(r.image, small, size, 0, 0, cv::INTER_AREA);
  if (small.channels() == 1) cv::cvtColor(small, small, cv::COLOR_GRAY2BGR);
  cv::cvtColor(small, *rgb, cv::COLOR_BGR2RGB);
  *net_camera = Camera{r.camera.fx * sx, r.camera.fy * sy, (r.camera.cx + 0.5) * sx - 0.5,
                       (r.camera.cy + 0.5) * sy - 0.5};
}

}  // namespace

NetworkInput MakeNetworkInput(const ImagePairResult& r, const cv::Mat& image0,
                              const cv::Mat& image1, const Camera& camera0, const Camera& camera1,
                              int rot0, int rot1, const cv::Size& network_size) {
  NetworkInput in;
  ToNetwork(image0, camera0, rot0, network_size, &in.net_image0, &in.net_camera0);
  ToNetwork(image1, camera1, rot1, network_size, &in.net_image1, &in.net_camera1);
  const GeometricPoseResult& g = r.geometric;
  in.status = g.status;
  if (g.ok()) {
    in.theta_g = g.theta;
    in.lambda_g = g.uncertainty.inverse_variances;
  }
  for (size_t i = 0; i < r.matches.size(); ++i) {
    const Eigen::Vector2d na = r.camera0.Normalize(r.matches.x0[i]),
                          nb = r.camera1.Normalize(r.matches.x1[i]);
    in.normalized.emplace_back(na.x(), na.y(), nb.x(), nb.y());
    in.inlier.push_back(i < g.inlier_mask.size() && g.inlier_mask[i]);
  }
  return in;
}

}  // namespace uafusion
