#include "uafusion/geometry/camera.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace uafusion {
namespace {

TEST(Camera, ParseAndValidate) {
  const auto c = Camera::Parse("500,510.5,320,240");
  ASSERT_TRUE(c.has_value());
  EXPECT_DOUBLE_EQ(c->fy, 510.5);
  EXPECT_TRUE(c->IsValid());
  EXPECT_FALSE(Camera::Parse("500,510,320").has_value());
  EXPECT_FALSE(Camera::Parse("500,abc,320,240").has_value());
  EXPECT_FALSE(Camera::Parse("500,5x,320,240").has_value());
  const auto zero = Camera::Parse("0,500,320,240");
  ASSERT_TRUE(zero.has_value());
  EXPECT_FALSE(zero->IsValid());
  EXPECT_THROW(zero->Check(), std::invalid_argument);
  EXPECT_THROW((Camera{500, -1, 0, 0}.Check()), std::invalid_argument);
  // Finite but absurd: K^-1 would overflow or the principal point is nowhere near an image.
  EXPECT_FALSE((Camera{1e-300, 1e-300, 0, 0}.IsValid()));
  EXPECT_FALSE((Camera{1e12, 1e12, 0, 0}.IsValid()));
  EXPECT_FALSE((Camera{500, 500, 1e300, 0}.IsValid()));
  EXPECT_FALSE((Camera{500, 500, 0, std::nan("")}.IsValid()));
}

TEST(Camera, NormalizeProjectRoundTripAndK) {
  const Camera c{500, 520, 320, 240};
  const Eigen::Vector3d X(0.3, -0.2, 4.0);
  const Eigen::Vector2d px = c.Project(X);
  EXPECT_TRUE(c.Normalize(px).isApprox(X.head<2>() / X.z(), 1e-14));
  EXPECT_TRUE((c.K() * X).hnormalized().isApprox(px, 1e-14));
  const auto back = Camera::FromK(c.K());
  ASSERT_TRUE(back.has_value());
  EXPECT_DOUBLE_EQ(back->cx, 320);
  Eigen::Matrix3d skew = c.K();
  skew(0, 1) = 3.0;
  EXPECT_FALSE(Camera::FromK(skew).has_value());
}

TEST(Camera, ScaledKeepsPixelCentres) {
  // Halving a 640-wide image: the old pixel centre 0 sits at -0.25 in the new image.
  const Camera c{500, 500, 319.5, 239.5};
  const Camera h = c.Scaled(0.5);
  EXPECT_DOUBLE_EQ(h.fx, 250);
  EXPECT_DOUBLE_EQ(h.cx, 159.5);  // still the centre of a 320-wide image
  const Eigen::Vector3d X(0.1, 0.2, 3.0);
  EXPECT_NEAR(h.Project(X).x(), (c.Project(X).x() + 0.5) * 0.5 - 0.5, 1e-12);
}

}  // namespace
}  // namespace uafusion
