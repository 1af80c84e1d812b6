#include "uafusion/train/cache_batch.h"

#include <algorithm>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "uafusion/fusion/bayes_fusion.h"
#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

std::vector<int> SelectPoints(int n, int max_points, std::mt19937_64* rng) {
  std::vector<int> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  if (n <= max_points) return idx;
  if (rng) {
    std::shuffle(idx.begin(), idx.end(), *rng);
    idx.resize(max_points);
    std::sort(idx.begin(), idx.end());
    return idx;
  }
  std::vector<int> out(max_points);
  for (int i = 0; i < max_points; ++i) out[i] = static_cast<int>((int64_t(i) * n) / max_points);
  return out;
}

namespace {

// RGB uint8 -> [3, H, W] float, resized and normalized.
torch::Tensor ImageTensor(const cv::Mat& rgb, const NetConfig& c) {
  cv::Mat img = rgb;
  if (img.cols != c.image_width || img.rows != c.image_height)
    cv::resize(img, img, cv::Size(c.image_width, c.image_height), 0, 0, cv::INTER_AREA);
  cv::Mat f;
  img.convertTo(f, CV_32FC3, 1.0 / 255.0);
  torch::Tensor t = torch::from_blob(f.data, {f.rows, f.cols, 3}, torch::kFloat32).clone();
  t = t.permute({2, 0, 1});
  const torch::Tensor mean =
      torch::tensor({c.image_mean[0], c.image_mean[1], c.image_mean[2]}, torch::kFloat32)
          .view({3, 1, 1});
  const torch::Tensor sd =
      torch::tensor({c.image_std[0], c.image_std[1], c.image_std[2]}, torch::kFloat32)
          .view({3, 1, 1});
  return (t - mean) / sd;
}

torch::Tensor PoseTensor(const PoseVector& v) {
  return torch::tensor({v[0], v[1], v[2], v[3], v[4]}, torch::kFloat64).to(torch::kFloat32);
}

// NetConfig::geometry_input's features of one pair (net/pose_net.h, kGeometryFeatures).
torch::Tensor GeometryFeatures(const NetworkInput& p) {
  std::array<float, kGeometryFeatures> g{};
  const bool ok = p.geometry_ok();
  for (int j = 0; j < 5; ++j)
    g[j] = ok && p.lambda_g[j] > 0 ? static_cast<float>(std::log(p.lambda_g[j]) / 10.0) : 0.0f;
  const auto inliers = std::count(p.inlier.begin(), p.inlier.end(), uint8_t{1});
  g[5] = ok ? 1.0f : 0.0f;
  g[6] = static_cast<float>(std::log1p(static_cast<double>(inliers)) / 5.0);
  g[7] = p.inlier.empty() ? 0.0f : static_cast<float>(inliers) / p.inlier.size();
  return torch::tensor(std::vector<float>(g.begin(), g.end()), torch::kFloat32);
}

// NetConfig::pose_from_geometry's input of one pair (net/pose_net.h, kGeometricPoseFeatures):
// theta_g's unit t (the conventions of geometry/pose_parameterization.h) and Euler angles.
torch::Tensor GeometricPoseFeatures(const NetworkInput& p, bool hidden) {
  if (hidden || !p.geometry_ok())
    return torch::tensor({0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f}, torch::kFloat32);
  const PoseVector& g = p.theta_g;
  const Eigen::Vector3d t = UnitTranslationFromAngles<double>(g[kAlpha], g[kBeta]);
  return torch::tensor({t.x(), t.y(), t.z(), g[kYaw], g[kPitch], g[kRoll], 1.0}, torch::kFloat64)
      .to(torch::kFloat32);
}

}  // namespace

PoseBatch MakePoseBatch(const std::vector<const NetworkInput*>& inputs, const NetConfig& c,
                        const std::vector<uint64_t>* seeds) {
  const int64_t B = static_cast<int64_t>(inputs.size());
  const int C = c.point_channels();
  std::vector<std::vector<int>> chosen;
  std::vector<bool> hide_geometry;  // NetConfig::inlier_dropout, in training only
  int64_t N = 0;
  for (size_t i = 0; i < inputs.size(); ++i) {
    std::mt19937_64 rng(seeds ? seeds->at(i) : 0);
    chosen.push_back(SelectPoints(static_cast<int>(inputs[i]->normalized.size()), c.max_points,
                                  seeds ? &rng : nullptr));
    N = std::max<int64_t>(N, chosen.back().size());
    hide_geometry.push_back(seeds && c.inlier_dropout > 0 &&
                            std::uniform_real_distribution<double>(0, 1)(rng) < c.inlier_dropout);
  }
  PoseBatch b;
  std::vector<torch::Tensor> images, theta_g, log_lambda_g, geometry, geometric_pose;
  b.input.points = torch::zeros({B, N, C});
  b.input.mask = torch::zeros({B, N}, torch::kBool);
  b.geometry_ok = torch::zeros({B}, torch::kBool);
  auto points = b.input.points.accessor<float, 3>();
  auto mask = b.input.mask.accessor<bool, 2>();
  for (int64_t i = 0; i < B; ++i) {
    const NetworkInput& p = *inputs[i];
    // Without the ResNet the images are not read (correspondence-level samples have none).
    if (c.use_resnet)
      images.push_back(torch::cat({ImageTensor(p.net_image0, c), ImageTensor(p.net_image1, c)}, 0));
    if (c.geometry_input)
      geometry.push_back(hide_geometry[i] ? torch::zeros({kGeometryFeatures})
                                          : GeometryFeatures(p));
    if (c.pose_from_geometry) geometric_pose.push_back(GeometricPoseFeatures(p, hide_geometry[i]));
    for (size_t k = 0; k < chosen[i].size(); ++k) {
      const int m = chosen[i][k];
      for (int j = 0; j < 4; ++j) points[i][k][j] = p.normalized[m][j];
      if (c.inlier_input) points[i][k][4] = p.inlier[m] && !hide_geometry[i] ? 1.0f : 0.0f;
      mask[i][k] = true;
    }
    theta_g.push_back(PoseTensor(p.theta_g));
    PoseVector ll;
    for (int j = 0; j < 5; ++j)
      ll[j] = p.geometry_ok() && p.lambda_g[j] > 0 ? std::max(kLogZero, std::log(p.lambda_g[j]))
                                                   : kLogZero;
    log_lambda_g.push_back(PoseTensor(ll));
    b.geometry_ok[i] = p.geometry_ok();
  }
  if (c.use_resnet) b.input.images = torch::stack(images);
  if (c.geometry_input) b.input.geometry = torch::stack(geometry);
  if (c.pose_from_geometry) b.input.geometric_pose = torch::stack(geometric_pose);
  b.theta_g = torch::stack(theta_g);
  b.log_lambda_g = torch::stack(log_lambda_g);
  return b;
}

PoseBatch MakePoseBatch(const std::vector<CachedPair>& pairs, const NetConfig& c,
                        const std::vector<uint64_t>* seeds) {
  std::vector<const NetworkInput*> inputs;
  std::vector<torch::Tensor> theta_gt;
  for (const CachedPair& p : pairs) {
    inputs.push_back(&p);
    theta_gt.push_back(PoseTensor(p.theta_gt));
  }
  PoseBatch b = MakePoseBatch(inputs, c, seeds);
  b.theta_gt = torch::stack(theta_gt);
  return b;
}

}  // namespace uafusion
