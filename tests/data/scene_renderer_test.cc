#include "uafusion/data/scene_renderer.h"

#include <gtest/gtest.h>

#include "render_util.h"

namespace uafusion {
namespace {

TEST(SceneRenderer, DepthAndColourAgreeAcrossViewsUnderTheTruePose) {
  const auto p = testing::RenderRoomPair(3, 160, 120, 0.0);
  const Eigen::Matrix3d& R = p.cam1_from_cam0.R;
  int checked = 0, depth_ok = 0, colour_ok = 0;
  for (int y = 2; y < 118; y += 3)
    for (int x = 2; x < 158; x += 3) {
      const float z0 = p.view0.depth.at<float>(y, x);
      ASSERT_GT(z0, 0.0f);  // inside a closed room every ray hits
      const Eigen::Vector3d X =
          z0 * Eigen::Vector3d(p.camera.Normalize({double(x), double(y)}).homogeneous());
      const Eigen::Vector3d Y = R * X + p.t_metric;
      const Eigen::Vector2d q = p.camera.Project(Y);
      const int u = static_cast<int>(std::lround(q.x())), v = static_cast<int>(std::lround(q.y()));
      if (u < 1 || v < 1 || u > 158 || v > 118) continue;
      const float z1 = p.view1.depth.at<float>(v, u);
      if (z1 < 0.98 * Y.z()) continue;  // occluded in view 1
      ++checked;
      depth_ok += std::abs(z1 - Y.z()) < 0.03 * Y.z();
      const cv::Vec3b a = p.view0.image.at<cv::Vec3b>(y, x), b = p.view1.image.at<cv::Vec3b>(v, u);
      // Exposure differs by 5%; rounding to the nearest pixel and edges add some more.
      colour_ok += std::abs(1.05 * a[1] - b[1]) < 30;
    }
  ASSERT_GT(checked, 500);
  EXPECT_GT(depth_ok, 0.95 * checked);
  EXPECT_GT(colour_ok, 0.85 * checked);
}

TEST(SceneRenderer, SameSeedSameBytes) {
  const auto a = testing::RenderRoomPair(5, 96, 64);
  const auto b = testing::RenderRoomPair(5, 96, 64);
  EXPECT_EQ(cv::norm(a.view0.image, b.view0.image, cv::NORM_INF), 0.0);
  const auto c = testing::RenderRoomPair(6, 96, 64);
  EXPECT_GT(cv::norm(a.view0.image, c.view0.image, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace uafusion
