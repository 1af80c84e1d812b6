#include "uafusion/data/scene_renderer.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>
#include <set>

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

// A cylinder (side and cap) and a box with a user image texture before a noise backdrop.
RenderedPair CylinderAndImageScene(bool with_images) {
  RenderedPair p;
  SceneRenderer& s = p.pair.scene;
  s.AddBox({{-20, -20, -20}, {20, 20, 20}, true, {TexturePattern::kNoise, 1, 2.0, 1.0}});
  s.AddCylinder({{-0.6, 4.0}, 0.7, -0.8, 0.6, {TexturePattern::kNoise, 2, 5.0, 1.0}});
  SurfaceTexture image_tex{TexturePattern::kImage, 3, 0.5, 1.0, 0};
  s.AddBox({{0.4, -0.5, 3.5}, {1.4, 0.5, 4.5}, false, image_tex});
  if (with_images) {
    cv::Mat img(64, 48, CV_32FC3);
    cv::randu(img, 0.0, 1.0);
    cv::GaussianBlur(img, img, cv::Size(), 1.0);
    s.SetImageTextures(std::make_shared<const std::vector<cv::Mat>>(1, img));
  }
  p.camera = Camera{150, 150, 79.5, 59.5};
  // Camera 0 at the origin looking down +z and a little down at the cylinder's top cap.
  p.pair.R0 = Eigen::AngleAxisd(0.25, Eigen::Vector3d::UnitX()).toRotationMatrix().transpose();
  p.pair.t0 = Eigen::Vector3d(0, 0.9, 0);
  p.pair.R1 = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).toRotationMatrix() * p.pair.R0;
  p.pair.t1 = p.pair.t0 + Eigen::Vector3d(-0.3, 0.05, 0.1);
  return p;
}

TEST(SceneRenderer, CylindersAndImageTexturesAgreeAcrossViews) {
  RenderedPair p = CylinderAndImageScene(true);
  RenderOptions o;
  o.noise_sigma = 0.0;
  p.view0 = p.pair.scene.Render(p.pair.R0, p.pair.t0, p.camera, 160, 120, o);
  o.exposure = 1.05;
  p.view1 = p.pair.scene.Render(p.pair.R1, p.pair.t1, p.camera, 160, 120, o);
  p.cam1_from_cam0.R = p.pair.R1 * p.pair.R0.transpose();
  p.t_metric = p.pair.t1 - p.cam1_from_cam0.R * p.pair.t0;
  ExpectViewsConsistent(p, "cylinder + image texture");
  // The side, a cap and the image box are all in view; the side is curved, the cap flat.
  std::set<int> seen(p.view0.surface.begin<int>(), p.view0.surface.end<int>());
  const int side = 6 * 2, cap_top = side + 1;
  EXPECT_TRUE(seen.count(side));
  EXPECT_TRUE(seen.count(cap_top));
  EXPECT_TRUE(seen.count(6 + 4));  // the image box's face at z = 3.5
  EXPECT_FALSE(p.pair.scene.IsFlat(side));
  EXPECT_TRUE(p.pair.scene.IsFlat(cap_top));
  EXPECT_TRUE(p.pair.scene.IsTextured(6 + 4));
}

TEST(SceneRenderer, ImageTextureWithoutImagesIsAProgrammerError) {
  const RenderedPair p = CylinderAndImageScene(false);
  EXPECT_THROW(p.pair.scene.Render(p.pair.R0, p.pair.t0, p.camera, 32, 32, RenderOptions()),
               std::invalid_argument);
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
