#include "uafusion/pipeline/network_input.h"

#include <opencv2/imgproc.hpp>

#include "uafusion/features/image_loading.h"

namespace uafusion {

namespace {

// The image and K after rot quarter turns, then resized to size (pixel centres kept).
void ToNetwork(const cv::Mat& bgr, const Camera& camera, int rot, const cv::Size& size,
               cv::Mat* rgb, Camera* net_camera) {
  const PreparedImage r = PrepareImage(bgr, camera, rot, 0);
  cv::Mat small;
  cv::resize(r.image, small, size, 0, 0, cv::INTER_AREA);
  if (small.channels() == 1) cv::cvtColor(small, small, cv::COLOR_GRAY2BGR);
  cv::cvtColor(small, *rgb, cv::COLOR_BGR2RGB);
  *net_camera = NetworkCamera(r.camera, r.image.size(), size);
}

}  // namespace

Camera NetworkCamera(const Camera& c, const cv::Size& image_size, const cv::Size& network_size) {
  const double sx = static_cast<double>(network_size.width) / image_size.width,
               sy = static_cast<double>(network_size.height) / image_size.height;
  // Pixel centres at integers: the image edge -0.5 maps to -0.5, so u' = s (u + 0.5) - 0.5.
  return Camera{c.fx * sx, c.fy * sy, (c.cx + 0.5) * sx - 0.5, (c.cy + 0.5) * sy - 0.5};
}

NetworkInput MakeNetworkInput(const ImagePairResult& r, const cv::Mat& image0,
                              const cv::Mat& image1, const Camera& camera0, const Camera& camera1,
                              int rot0, int rot1, const cv::Size& network_size) {
  NetworkInput in;
  SetNetworkImages(image0, image1, camera0, camera1, rot0, rot1, network_size, &in);
  SetNetworkGeometry(r.geometric, r.matches, r.camera0, r.camera1, &in);
  return in;
}

void SetNetworkImages(const cv::Mat& image0, const cv::Mat& image1, const Camera& camera0,
                      const Camera& camera1, int rot0, int rot1, const cv::Size& network_size,
                      NetworkInput* in) {
  ToNetwork(image0, camera0, rot0, network_size, &in->net_image0, &in->net_camera0);
  ToNetwork(image1, camera1, rot1, network_size, &in->net_image1, &in->net_camera1);
}

void SetNetworkGeometry(const GeometricPoseResult& g, const Correspondences& matches,
                        const Camera& camera0, const Camera& camera1, NetworkInput* in) {
  in->status = g.status;
  in->theta_g = g.ok() ? g.theta : PoseVector::Zero();
  // First order: the sigma correction changes the reported sigma, not the fusion's input.
  in->sigma_scale = g.ok() ? g.sigma_scale : PoseVector::Ones();
  in->lambda_g =
      g.ok() ? PoseVector(g.uncertainty.inverse_variances.cwiseProduct(in->sigma_scale.cwiseAbs2()))
             : PoseVector::Zero();
  in->minima = g.ok() ? g.minima : std::vector<WeightedMinimum>();
  in->normalized.clear();
  in->inlier.clear();
  for (size_t i = 0; i < matches.size(); ++i) {
    const Eigen::Vector2d na = camera0.Normalize(matches.x0[i]),
                          nb = camera1.Normalize(matches.x1[i]);
    in->normalized.emplace_back(na.x(), na.y(), nb.x(), nb.y());
    in->inlier.push_back(i < g.inlier_mask.size() && g.inlier_mask[i]);
  }
}

}  // namespace uafusion
