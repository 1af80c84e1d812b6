#include "uafusion/solvers/essential_decomposition.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "uafusion/geometry/skew.h"
#include "uafusion/util/random.h"

namespace uafusion {
namespace {

struct Scene {
  RelativePose truth;
  std::vector<Eigen::Vector3d> x0, x1;
};

Scene RandomScene(uint64_t seed, int n = 8) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Scene s;
  // The axis before the angle, and each vector's last coordinate first: see util/random.h.
  const Eigen::Vector3d axis = DrawLastFirst<3>([&] { return u(rng); }).normalized();
  s.truth.R = Eigen::AngleAxisd(0.4 * u(rng), axis).toRotationMatrix();
  s.truth.t = DrawLastFirst<3>([&] { return u(rng); }).normalized();
  for (int k = 0; k < n; ++k) {
    const double z = 6.0 + 2.0 * u(rng), y = 2.0 * u(rng);
    const Eigen::Vector3d X(2.0 * u(rng), y, z);
    const Eigen::Vector3d Y = s.truth.R * X + s.truth.t;
    s.x0.push_back(X / X.z());
    s.x1.push_back(Y / Y.z());
  }
  return s;
}

TEST(EssentialDecomposition, TheFourFactorizationsGiveE) {
  const Scene s = RandomScene(1);
  const Eigen::Matrix3d E = Skew(s.truth.t) * s.truth.R;
  for (const RelativePose& p : DecomposeEssential(E)) {
    EXPECT_NEAR(p.R.determinant(), 1.0, 1e-12);
    EXPECT_NEAR(p.t.norm(), 1.0, 1e-12);
    const Eigen::Matrix3d F = Skew(p.t) * p.R;
    EXPECT_LT(std::min((F - E).norm(), (F + E).norm()), 1e-9);
  }
}

TEST(EssentialDecomposition, TheClosedFormGivesTheSvdsFactorizations) {
  // On exact essential matrices of random poses, at any scale and sign, both give the same four
  // (R, t), each R a rotation.
  for (uint64_t seed = 0; seed < 50; ++seed) {
    const Scene s = RandomScene(100 + seed);
    const double scale =
        (seed % 2 ? -1.0 : 1.0) * std::pow(10.0, static_cast<double>(seed % 7) - 3);
    const Eigen::Matrix3d E = scale * Skew(s.truth.t) * s.truth.R;
    const auto svd = DecomposeEssential(E);
    for (const RelativePose& p : DecomposeExactEssential(E)) {
      EXPECT_LT((p.R * p.R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-10);
      EXPECT_NEAR(p.R.determinant(), 1.0, 1e-10);
      double closest = 1e9;
      for (const RelativePose& q : svd)
        closest = std::min(closest, (p.R - q.R).norm() + (p.t - q.t).norm());
      EXPECT_LT(closest, 1e-9) << "seed " << seed;
    }
  }
}

TEST(EssentialDecomposition, CheiralityPicksTheTruePose) {
  for (uint64_t seed = 0; seed < 50; ++seed) {
    const Scene s = RandomScene(seed);
    const auto p = PoseWithPointsInFront(Skew(s.truth.t) * s.truth.R, s.x0, s.x1);
    ASSERT_TRUE(p.has_value()) << "seed " << seed;
    EXPECT_LT((p->R - s.truth.R).norm(), 1e-9);
    EXPECT_LT((p->t - s.truth.t).norm(), 1e-9);
  }
}

TEST(EssentialDecomposition, NoPoseWhenThePointsCannotAllBeInFront) {
  // Four points in front under the truth and four behind camera 0 on the same rays (-X projects
  // to the same x0): every correspondence fits E, but no factorization puts all eight in front.
  const Scene a = RandomScene(4, 4);
  std::vector<Eigen::Vector3d> x0 = a.x0, x1 = a.x1;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d X = -6.0 * a.x0[k];
    const Eigen::Vector3d Y = a.truth.R * X + a.truth.t;
    x0.push_back(X / X.z());
    x1.push_back(Y / Y.z());
  }
  const Eigen::Matrix3d E = Skew(a.truth.t) * a.truth.R;
  for (size_t k = 0; k < x0.size(); ++k) EXPECT_NEAR(x1[k].dot(E * x0[k]), 0.0, 1e-9);
  EXPECT_FALSE(PoseWithPointsInFront(E, x0, x1).has_value());
  EXPECT_TRUE(PoseWithPointsInFront(E, a.x0, a.x1).has_value());
}

TEST(EssentialDecomposition, MostPointsInFrontAgreesWithOpenCvsRecoverPose) {
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const Scene s = RandomScene(100 + seed, 50);
    Eigen::Matrix3d E = Skew(s.truth.t) * s.truth.R;
    std::vector<cv::Point2d> p0, p1;
    for (size_t k = 0; k < s.x0.size(); ++k) {
      p0.emplace_back(s.x0[k].x(), s.x0[k].y());
      p1.emplace_back(s.x1[k].x(), s.x1[k].y());
    }
    cv::Mat Ecv, R, t, mask(static_cast<int>(p0.size()), 1, CV_8U, cv::Scalar(1));
    cv::eigen2cv(E, Ecv);
    const int cv_good = cv::recoverPose(Ecv, p0, p1, cv::Mat::eye(3, 3, CV_64F), R, t, mask);
    std::vector<bool> in_front;
    const RelativePose ours =
        MostPointsInFront(E, s.x0, s.x1, std::vector<bool>(s.x0.size(), true), 50.0, &in_front);
    Eigen::Matrix3d Re;
    Eigen::Vector3d te;
    cv::cv2eigen(R, Re);
    cv::cv2eigen(t, te);
    EXPECT_LT((ours.R - Re).norm(), 1e-9) << "seed " << seed;
    EXPECT_LT((ours.t - te.normalized()).norm(), 1e-9) << "seed " << seed;
    EXPECT_EQ(std::count(in_front.begin(), in_front.end(), true), cv_good);
  }
}

}  // namespace
}  // namespace uafusion
