#include "uafusion/data/scene_renderer.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "render_util.h"

namespace uafusion {
namespace {

using testing::RenderedPair;
using testing::RenderPresetPair;

// Projects view 0's pixels into view 1 with the true pose and depth; where view 1 sees the same
// surface (not occluded), the depth must agree and the colour must agree up to the exposure.
void ExpectViewsConsistent(const RenderedPair& p, const std::string& what) {
  const Eigen::Matrix3d& R = p.cam1_from_cam0.R;
  const int w = p.view0.image.cols, h = p.view0.image.rows;
  int checked = 0, depth_ok = 0, colour_ok = 0;
  for (int y = 2; y < h - 2; y += 3)
    for (int x = 2; x < w - 2; x += 3) {
      const float z0 = p.view0.depth.at<float>(y, x);
      if (z0 <= 0.0f) continue;
      const Eigen::Vector3d X =
          z0 * Eigen::Vector3d(p.camera.Normalize({double(x), double(y)}).homogeneous());
      const Eigen::Vector3d Y = R * X + p.t_metric;
      if (Y.z() <= 0) continue;
      const Eigen::Vector2d q = p.camera.Project(Y);
      const int u = static_cast<int>(std::lround(q.x())), v = static_cast<int>(std::lround(q.y()));
      if (u < 1 || v < 1 || u > w - 2 || v > h - 2) continue;
      const float z1 = p.view1.depth.at<float>(v, u);
      if (z1 < 0.98 * Y.z() || p.view1.surface.at<int>(v, u) != p.view0.surface.at<int>(y, x))
        continue;
      ++checked;
      depth_ok += std::abs(z1 - Y.z()) < 0.03 * Y.z();
      const cv::Vec3b a = p.view0.image.at<cv::Vec3b>(y, x), b = p.view1.image.at<cv::Vec3b>(v, u);
      colour_ok +=
          std::abs(1.05 * a[1] - b[1]) < 30;  // exposure 1.05; rounding to a pixel and edges
    }
  ASSERT_GT(checked, 200) << what;
  EXPECT_GT(depth_ok, 0.97 * checked) << what;
  EXPECT_GT(colour_ok, 0.85 * checked) << what;
}

TEST(SceneRenderer, DepthAndColourAgreeAcrossViewsForEveryPreset) {
  for (auto preset :
       {ScenePreset::kIndoor, ScenePreset::kObject, ScenePreset::kShapes, ScenePreset::kPlanar})
    for (uint64_t seed : {3, 4}) {
      const auto p = RenderPresetPair(preset, CameraMotion::kGeneral, seed, 160, 120, 0.0);
      ExpectViewsConsistent(p, ToString(preset) + " seed " + std::to_string(seed));
    }
}

TEST(SceneRenderer, PlanarPresetPointsSatisfyOneHomography) {
  const auto p = RenderPresetPair(ScenePreset::kPlanar, CameraMotion::kGeneral, 5, 160, 120, 0.0);
  // The plane from three back-projected pixels of view 0, then H = K (R - t n^T / d) K^-1.
  auto back = [&](int x, int y) {
    return Eigen::Vector3d(p.view0.depth.at<float>(y, x) *
                           p.camera.Normalize({double(x), double(y)}).homogeneous());
  };
  const Eigen::Vector3d A = back(20, 20), B = back(140, 25), C = back(80, 100);
  const Eigen::Vector3d n = (B - A).cross(C - A).normalized();
  const double d = n.dot(A);  // n . X = d on the plane
  const Eigen::Matrix3d K = p.camera.K();
  const Eigen::Matrix3d H = K * (p.cam1_from_cam0.R + p.t_metric * n.transpose() / d) * K.inverse();
  double worst = 0;
  for (int y = 5; y < 115; y += 7)
    for (int x = 5; x < 155; x += 7) {
      const float z0 = p.view0.depth.at<float>(y, x);
      ASSERT_GT(z0, 0.0f);
      const Eigen::Vector3d X =
          z0 * Eigen::Vector3d(p.camera.Normalize({double(x), double(y)}).homogeneous());
      const Eigen::Vector2d via_depth = p.camera.Project(p.cam1_from_cam0.R * X + p.t_metric);
      const Eigen::Vector2d via_h = (H * Eigen::Vector3d(x, y, 1)).hnormalized();
      worst = std::max(worst, (via_depth - via_h).norm());
    }
  EXPECT_LT(worst, 0.05);  // pixels; the depth map is float
}

TEST(SceneRenderer, SameSeedSameBytesWhateverTheThreads) {
  ViewPairOptions vo;
  vo.width = 96;
  vo.height = 64;
  const SyntheticViewPair a = MakeViewPair(ScenePreset::kShapes, CameraMotion::kForward, 7, vo);
  RenderOptions one, two;
  two.num_threads = 2;
  const cv::Mat i1 = a.scene.Render(a.R0, a.t0, a.camera, 96, 64, one).image;
  const cv::Mat i2 = a.scene.Render(a.R0, a.t0, a.camera, 96, 64, two).image;
  EXPECT_EQ(cv::norm(i1, i2, cv::NORM_INF), 0.0);
  const SyntheticViewPair b = MakeViewPair(ScenePreset::kShapes, CameraMotion::kForward, 8, vo);
  EXPECT_GT(cv::norm(i1, b.scene.Render(b.R0, b.t0, b.camera, 96, 64, one).image, cv::NORM_INF),
            0.0);
}

TEST(ScenePresets, MotionTypesPointWhereTheySay) {
  ViewPairOptions vo;
  for (uint64_t seed = 0; seed < 5; ++seed) {
    const auto fwd = MakeViewPair(ScenePreset::kShapes, CameraMotion::kForward, seed, vo);
    const auto side = MakeViewPair(ScenePreset::kShapes, CameraMotion::kSideways, seed, vo);
    const auto rot = MakeViewPair(ScenePreset::kIndoor, CameraMotion::kRotation, seed, vo);
    // Camera 1's centre in camera 0's frame.
    auto c1_in_0 = [](const SyntheticViewPair& p) {
      const Eigen::Vector3d c1 = -p.R1.transpose() * p.t1;
      return Eigen::Vector3d(p.R0 * c1 + p.t0);
    };
    EXPECT_GT(c1_in_0(fwd).normalized().z(), 0.95);
    EXPECT_GT(std::abs(c1_in_0(side).normalized().x()), 0.95);
    EXPECT_LT(rot.baseline, 0.01);
  }
  EXPECT_EQ(ScenePresetFromString(ToString(ScenePreset::kObject)), ScenePreset::kObject);
  EXPECT_EQ(CameraMotionFromString(ToString(CameraMotion::kSideways)), CameraMotion::kSideways);
  EXPECT_FALSE(ScenePresetFromString("outdoor").has_value());
}

}  // namespace
}  // namespace uafusion
