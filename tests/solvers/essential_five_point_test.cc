#include "uafusion/solvers/essential_five_point.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "uafusion/geometry/skew.h"
#include "uafusion/util/random.h"

namespace uafusion {
namespace {

// Five points in front of both cameras of a random cam1_from_cam0 (x1 = R x0 + t), in normalized
// coordinates. planar: on one plane; baseline: |t| relative to the depths (about 4 to 12).
struct Sample {
  std::array<Eigen::Vector3d, 5> x0, x1;
  Eigen::Matrix3d E;  // the true essential matrix, unit norm
};

Sample RandomSample(uint64_t seed, bool planar = false, double baseline = 1.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // Each vector's last coordinate drawn first: see util/random.h.
  const Eigen::Vector3d axis = DrawLastFirst<3>([&] { return u(rng); }).normalized();
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3 * u(rng), axis).toRotationMatrix();
  const double tz = 0.3 * u(rng), ty = u(rng);
  const Eigen::Vector3d t = baseline * Eigen::Vector3d(u(rng), ty, tz).normalized();
  Sample s;
  const double ny = 0.2 * u(rng);
  const Eigen::Vector3d normal = Eigen::Vector3d(0.2 * u(rng), ny, 1.0).normalized();
  for (int k = 0; k < 5; ++k) {
    const double z = 8.0 + 4.0 * u(rng), y = 2.0 * u(rng);
    Eigen::Vector3d X(2.0 * u(rng), y, z);
    if (planar) X *= 8.0 / normal.dot(X);  // onto the plane normal . X = 8
    s.x0[k] = X / X.z();
    const Eigen::Vector3d Y = R * X + t;
    s.x1[k] = Y / Y.z();
  }
  s.E = Skew(t) * R;
  s.E /= s.E.norm();
  return s;
}

// The distance of E to the closest of the solutions, up to sign.
double DistanceToClosest(const Eigen::Matrix3d& E, const EssentialMatrices& solutions) {
  double best = 1e9;
  for (const Eigen::Matrix3d& S : solutions)
    best = std::min({best, (S - E).norm(), (S + E).norm()});
  return best;
}

TEST(EssentialFivePoint, RecoversTheTrueEssentialMatrixOnRandomProblems) {
  int found = 0;
  const int trials = 200;
  for (int seed = 0; seed < trials; ++seed) {
    const Sample s = RandomSample(seed);
    EssentialMatrices solutions;
    const int n = SolveEssentialFivePoint(s.x0, s.x1, &solutions);
    EXPECT_LE(n, 10);
    found += DistanceToClosest(s.E, solutions) < 1e-6;
  }
  // Exact data: the truth is among the solutions but for rare ill-conditioned draws.
  EXPECT_GE(found, trials * 99 / 100);
}

TEST(EssentialFivePoint, EverySolutionIsEssentialAndFitsTheFivePoints) {
  for (int seed = 0; seed < 50; ++seed) {
    const Sample s = RandomSample(1000 + seed);
    EssentialMatrices solutions;
    SolveEssentialFivePoint(s.x0, s.x1, &solutions);
    ASSERT_FALSE(solutions.empty());
    for (const Eigen::Matrix3d& E : solutions) {
      EXPECT_NEAR(E.norm(), 1.0, 1e-12);
      EXPECT_NEAR(E.determinant(), 0.0, 1e-8);
      const Eigen::Matrix3d trace = 2.0 * E * E.transpose() * E - (E * E.transpose()).trace() * E;
      EXPECT_LT(trace.norm(), 1e-8);
      for (int k = 0; k < 5; ++k) EXPECT_NEAR(s.x1[k].dot(E * s.x0[k]), 0.0, 1e-9);
    }
  }
}

TEST(EssentialFivePoint, SameSolutionsAsOpenCv) {
  // On exactly five points OpenCV's findEssentialMat returns every solution of its own 5-point
  // solver, stacked.
  for (int seed = 0; seed < 30; ++seed) {
    const Sample s = RandomSample(2000 + seed);
    std::vector<cv::Point2d> p0, p1;
    for (int k = 0; k < 5; ++k) {
      p0.emplace_back(s.x0[k].x(), s.x0[k].y());
      p1.emplace_back(s.x1[k].x(), s.x1[k].y());
    }
    const cv::Mat stacked = cv::findEssentialMat(p0, p1, cv::Mat::eye(3, 3, CV_64F), cv::RANSAC);
    ASSERT_EQ(stacked.rows % 3, 0);
    EssentialMatrices ours;
    SolveEssentialFivePoint(s.x0, s.x1, &ours);
    int matched = 0;
    for (int r = 0; r < stacked.rows; r += 3) {
      Eigen::Matrix3d E;
      cv::cv2eigen(stacked.rowRange(r, r + 3), E);
      matched += DistanceToClosest(E / E.norm(), ours) < 1e-6;
    }
    EXPECT_EQ(matched, stacked.rows / 3) << "seed " << seed;
  }
}

TEST(EssentialFivePoint, SturmRootsGiveTheEigenSolversSolutions) {
  // The default (the characteristic polynomial's real roots) against Eigen's EigenSolver on the
  // same action matrix, on general, planar and small-baseline samples. Where two real roots lie
  // closer than about 1e-3, both methods know them to about 1e-6 only and may differ there: a
  // few samples in a hundred at most.
  const int trials = 300;
  int same = 0;
  for (int seed = 0; seed < trials; ++seed) {
    const Sample s = RandomSample(5000 + seed, seed % 3 == 1, seed % 3 == 2 ? 0.08 : 1.0);
    EssentialMatrices sturm, eigen;
    SolveEssentialFivePoint(s.x0, s.x1, &sturm, ActionEigenvalues::kSturm);
    SolveEssentialFivePoint(s.x0, s.x1, &eigen, ActionEigenvalues::kEigenSolver);
    int matched = 0;
    for (const Eigen::Matrix3d& E : eigen) matched += DistanceToClosest(E, sturm) < 1e-6;
    const bool agree = sturm.size() == eigen.size() && matched == static_cast<int>(eigen.size());
    same += agree;
    if (!agree)
      std::printf("seed %d: %zu Sturm solutions, %zu EigenSolver's, %d of them matched\n", seed,
                  sturm.size(), eigen.size(), matched);
  }
  EXPECT_GE(same, trials * 98 / 100);
}

TEST(EssentialFivePoint, NearDegenerateConfigurations) {
  int planar_found = 0, small_baseline_found = 0;
  const int trials = 100;
  for (int seed = 0; seed < trials; ++seed) {
    EssentialMatrices solutions;
    const Sample planar = RandomSample(3000 + seed, /*planar=*/true);
    SolveEssentialFivePoint(planar.x0, planar.x1, &solutions);
    planar_found += DistanceToClosest(planar.E, solutions) < 1e-5;
    // A baseline of 1% of the depths: the essential matrix is still defined by the directions.
    const Sample small = RandomSample(4000 + seed, false, 0.08);
    SolveEssentialFivePoint(small.x0, small.x1, &solutions);
    small_baseline_found += DistanceToClosest(small.E, solutions) < 1e-5;
  }
  // The 5-point problem stays well posed on a plane (Nister's point), and for small baselines.
  EXPECT_GE(planar_found, trials * 95 / 100);
  EXPECT_GE(small_baseline_found, trials * 95 / 100);
}

TEST(EssentialFivePoint, RepeatedPointsAreDegenerate) {
  Sample s = RandomSample(7);
  s.x0[4] = s.x0[3];
  s.x1[4] = s.x1[3];
  EssentialMatrices solutions(3);
  EXPECT_EQ(SolveEssentialFivePoint(s.x0, s.x1, &solutions), 0);
  EXPECT_TRUE(solutions.empty());
}

}  // namespace
}  // namespace uafusion
