#include "uafusion/data/correspondence_generator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "test_util.h"

namespace uafusion {
namespace {

namespace fs = std::filesystem;

fs::path Dir(const std::string& name) { return testing::FreshTestDir("corr_test", name); }

bool InImage(const Eigen::Vector2d& px, int w, int h) {
  return px.x() >= 0 && px.y() >= 0 && px.x() <= w - 1 && px.y() <= h - 1;
}

// Every inlier: in front of both cameras, inside both images before noise, and its noisy
// matches within `sigmas` of its own noise (sigmas 0: exactly, up to rounding).
void ExpectInliersReproject(const CorrespondenceSample& s, double sigmas) {
  ASSERT_EQ(s.is_inlier.size(), s.matches.size());
  ASSERT_EQ(s.points.size(), s.matches.size());
  ASSERT_EQ(s.point_noise_px.size(), s.matches.size());
  EXPECT_NEAR((s.t_metric.normalized() - s.cam1_from_cam0.t).norm(), 0.0, 1e-12);
  for (size_t i = 0; i < s.matches.size(); ++i) {
    if (!s.is_inlier[i]) continue;
    const Eigen::Vector3d& X = s.points[i];
    const Eigen::Vector3d Y = s.cam1_from_cam0.R * X + s.t_metric;
    ASSERT_GT(X.z(), 0.0) << "seed " << s.seed << " match " << i;
    ASSERT_GT(Y.z(), 0.0) << "seed " << s.seed << " match " << i;
    const Eigen::Vector2d p0 = s.camera0.Project(X), p1 = s.camera1.Project(Y);
    EXPECT_TRUE(InImage(p0, s.width0, s.height0)) << "seed " << s.seed;
    EXPECT_TRUE(InImage(p1, s.width1, s.height1)) << "seed " << s.seed;
    const double tol = sigmas * s.point_noise_px[i] + 1e-6;
    EXPECT_LE((s.matches.x0[i] - p0).cwiseAbs().maxCoeff(), tol) << "seed " << s.seed;
    EXPECT_LE((s.matches.x1[i] - p1).cwiseAbs().maxCoeff(), tol) << "seed " << s.seed;
  }
}

void ExpectSameSample(const CorrespondenceSample& a, const CorrespondenceSample& b) {
  EXPECT_EQ(a.motion, b.motion);
  EXPECT_EQ(a.fov0_deg, b.fov0_deg);
  EXPECT_EQ(a.fov1_deg, b.fov1_deg);
  EXPECT_EQ(a.noise_px, b.noise_px);
  EXPECT_EQ(a.num_matches, b.num_matches);
  EXPECT_EQ(a.cam1_from_cam0.R, b.cam1_from_cam0.R);
  EXPECT_EQ(a.t_metric, b.t_metric);
  EXPECT_EQ(a.matches.x0, b.matches.x0);
  EXPECT_EQ(a.matches.x1, b.matches.x1);
  EXPECT_EQ(a.is_inlier, b.is_inlier);
  EXPECT_EQ(a.points, b.points);
}

TEST(CorrespondenceGenerator, SameSeedSameSampleOtherSeedsDiffer) {
  const CorrespondenceSceneOptions o;
  ExpectSameSample(DrawCorrespondenceSample(o, 42), DrawCorrespondenceSample(o, 42));
  const CorrespondenceSample a = DrawCorrespondenceSample(o, 1), b = DrawCorrespondenceSample(o, 2);
  EXPECT_TRUE(a.t_metric != b.t_metric || a.matches.x0 != b.matches.x0);
  EXPECT_NE(a.fov0_deg, b.fov0_deg);
  EXPECT_NE(CorrespondenceSampleSeed(7, 0), CorrespondenceSampleSeed(7, 1));
  EXPECT_NE(CorrespondenceSampleSeed(7, 0), CorrespondenceSampleSeed(8, 0));
}

TEST(CorrespondenceGenerator, EveryInlierReprojectsWithinItsNoise) {
  const CorrespondenceSceneOptions o;
  for (uint64_t seed = 0; seed < 60; ++seed)
    ExpectInliersReproject(DrawCorrespondenceSample(o, seed), 6.0);
  CorrespondenceSceneOptions exact;
  exact.min_noise_px = exact.max_noise_px = 0.0;
  for (uint64_t seed = 0; seed < 30; ++seed) {
    const CorrespondenceSample s = DrawCorrespondenceSample(exact, seed);
    EXPECT_EQ(s.noise_px, 0.0);
    ExpectInliersReproject(s, 0.0);
  }
}

TEST(CorrespondenceGenerator, DrawsStayInTheirRangesAndEveryMotionOccursOver200Seeds) {
  const CorrespondenceSceneOptions o;
  std::set<CorrespondenceMotion> motions;
  int general = 0, planar = 0, repeated = 0, separate_sizes = 0;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    const CorrespondenceSample s = DrawCorrespondenceSample(o, seed);
    motions.insert(s.motion);
    EXPECT_GE(s.fov0_deg, 20.0);
    EXPECT_LE(s.fov0_deg, 100.0);
    EXPECT_GE(s.fov1_deg, 20.0);
    EXPECT_LE(s.fov1_deg, 100.0);
    EXPECT_GE(s.outlier_ratio, 0.0);
    EXPECT_LE(s.outlier_ratio, 0.7 + 1e-9);
    EXPECT_GE(s.num_matches, 8) << "seed " << seed;
    EXPECT_LE(s.num_matches, 2000);
    EXPECT_GE(s.noise_px, 0.3);
    EXPECT_LE(s.noise_px, 2.0);
    EXPECT_GE(s.planar_share, 0.0);
    EXPECT_LE(s.planar_share, 1.0);
    EXPECT_NE(s.camera0.fx, s.camera1.fx);  // K0 != K1
    EXPECT_EQ(static_cast<int>(s.matches.size()), s.num_matches);
    const auto n_out = std::count(s.is_inlier.begin(), s.is_inlier.end(), false);
    EXPECT_NEAR(double(n_out) / s.num_matches, s.outlier_ratio, 1e-12);
    for (size_t i = 0; i < s.matches.size(); ++i)
      repeated += !s.is_inlier[i] && s.point_noise_px[i] > 0.0;
    general += s.planar_share == 0.0;
    planar += s.planar_share == 1.0;
    separate_sizes += s.width0 != s.width1 || s.height0 != s.height1;
  }
  EXPECT_EQ(motions.size(), static_cast<size_t>(kNumCorrespondenceMotions));
  EXPECT_GT(general, 25);  // 25% of 200 expected
  EXPECT_LT(general, 80);
  EXPECT_GT(planar, 12);  // 15%
  EXPECT_LT(planar, 55);
  EXPECT_GT(repeated, 0);
  EXPECT_GT(separate_sizes, 0);
}

TEST(CorrespondenceGenerator, BadOptionsNameTheirField) {
  CorrespondenceSceneOptions o;
  o.max_fov_deg = 10.0;
  try {
    o.Check();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_fov_deg"), std::string::npos) << e.what();
  }
  o = CorrespondenceSceneOptions();
  o.motion_weights.fill(0.0);
  EXPECT_THROW(o.Check(), std::invalid_argument);
}

TEST(CorrespondenceGenerator, ViewsThatBarelyMeetGiveFewerMatchesNotAThrow) {
  CorrespondenceSceneOptions o;  // a narrow camera stepping sideways past a near wall
  o.min_fov_deg = o.max_fov_deg = 20.0;
  o.separate_camera_probability = 0.0;
  o.min_near_depth = o.max_near_depth = 2.9;  // the views share ~2% of the image
  o.min_depth_ratio = o.max_depth_ratio = 1.0;
  o.general_scene_probability = 1.0;
  o.planar_scene_probability = 0.0;
  o.motion_weights = {0, 0, 0, 1, 0};
  o.min_matches = o.max_matches = 500;
  o.max_redraws = 2;
  int fewer = 0;
  for (uint64_t seed = 0; seed < 5; ++seed) {
    const CorrespondenceSample s = DrawCorrespondenceSample(o, seed);
    EXPECT_EQ(s.drawn_matches, 500);
    EXPECT_LE(s.num_matches, 500);
    if (s.num_matches < 500) {
      ++fewer;
      EXPECT_EQ(s.geometry_draws, 2);
    }
    EXPECT_LE(s.outlier_ratio, o.max_outlier_ratio);
    ExpectInliersReproject(s, 6.0);
  }
  EXPECT_GT(fewer, 0);
  o.min_near_depth = o.max_near_depth = 1.5;  // no overlap at all: an empty sample
  const CorrespondenceSample none = DrawCorrespondenceSample(o, 0);
  EXPECT_EQ(none.num_matches, 0);
  EXPECT_EQ(none.outlier_ratio, 0.0);
}

// A clean general scene: no outliers, half a pixel of noise, hundreds of matches.
CorrespondenceSceneOptions CleanGeneral() {
  CorrespondenceSceneOptions o;
  o.general_scene_probability = 1.0;
  o.planar_scene_probability = 0.0;
  o.motion_weights = {1, 0, 0, 0, 0};
  o.min_near_depth = 3.0;
  o.max_near_depth = 5.0;
  o.min_fov_deg = 50.0;
  o.max_fov_deg = 70.0;
  o.min_noise_px = o.max_noise_px = 0.5;
  o.min_outlier_ratio = o.max_outlier_ratio = 0.0;
  o.min_matches = o.max_matches = 400;
  return o;
}

TEST(CorrespondenceGenerator, SolverRecoversACleanGeneralSample) {
  const CorrespondenceSample s = DrawCorrespondenceSample(CleanGeneral(), 5);
  ASSERT_EQ(s.num_matches, 400);
  const CachedPair p = SolveCorrespondenceSample(s, GeometricPoseOptions(), 3, 64, 48);
  ASSERT_TRUE(p.geometry_ok()) << ToString(p.status);
  const PoseVector d = ThetaDifference(p.theta_gt, p.theta_g);
  EXPECT_LT(d.cwiseAbs().maxCoeff(), 0.02) << d.transpose();
  EXPECT_GT(p.lambda_g.minCoeff(), 0.0);
  EXPECT_EQ(p.index, 3);
  EXPECT_EQ(p.image0, "corr/5/0");
  EXPECT_EQ(p.image1.rfind("corr/5/1?motion=handheld&fov=", 0), 0u) << p.image1;
  EXPECT_NE(p.image1.find("&outliers=0.00&n=400"), std::string::npos) << p.image1;
  EXPECT_EQ(p.px.size(), 400u);
  EXPECT_GT(std::count(p.inlier.begin(), p.inlier.end(), 1), 350);
  EXPECT_EQ(p.net_image0.at<cv::Vec3b>(10, 10), cv::Vec3b(128, 128, 128));
  EXPECT_NEAR(p.net_camera0.fx, s.camera0.fx * 64.0 / s.width0, 1e-9);
  EXPECT_NEAR(p.net_camera1.fy, s.camera1.fy * 48.0 / s.height1, 1e-9);
  // The normalized points are the pixels through each camera's own K.
  const Eigen::Vector2d n1 = s.camera1.Normalize(s.matches.x1[7]);
  EXPECT_NEAR(p.normalized[7][2], n1.x(), 1e-6);
  EXPECT_EQ(Eigen::Vector3d(p.cam1_from_cam0.topRightCorner<3, 1>()), s.t_metric);
}

TEST(CorrespondenceGenerator, SolvedRowRoundTripsThroughTheCache) {
  const CorrespondenceSample s = DrawCorrespondenceSample(CorrespondenceSceneOptions(), 11);
  const CachedPair p = SolveCorrespondenceSample(s, GeometricPoseOptions(), 0, 32, 24);
  const fs::path path = Dir("rt") / "c.h5";
  std::string err;
  {
    auto w = TrainingCacheWriter::Create(path.string(), 32, 24, "unit", 1, &err);
    ASSERT_TRUE(w) << err;
    ASSERT_TRUE(w->Append(p));
  }
  const auto r = TrainingCacheReader::Open(path.string(), &err);
  ASSERT_TRUE(r) << err;
  const auto q = r->Read(0, &err);
  ASSERT_TRUE(q) << err;
  EXPECT_EQ(q->image1, p.image1);
  EXPECT_EQ(q->status, p.status);
  EXPECT_EQ(q->theta_g, p.theta_g);
  EXPECT_EQ(q->lambda_g, p.lambda_g);
  EXPECT_EQ(q->covariance_g, p.covariance_g);
  EXPECT_EQ(q->theta_gt, p.theta_gt);
  EXPECT_EQ(q->cam1_from_cam0, p.cam1_from_cam0);
  EXPECT_EQ(q->inlier, p.inlier);
  EXPECT_EQ(q->px, p.px);
  EXPECT_EQ(q->report, p.report);
  EXPECT_EQ(cv::norm(q->net_image1, p.net_image1, cv::NORM_INF), 0.0);
}

TEST(CorrespondenceGenerator, CacheOfSixRowsResumesWithoutRedoingThem) {
  const fs::path d = Dir("gen");
  CorrespondenceCacheOptions o;
  o.count = 6;
  o.seed = 3;
  o.width = 32;
  o.height = 24;
  o.num_threads = 2;
  o.rows_per_part = 2;
  std::string err;
  const std::string out = (d / "c.h5").string();
  const auto first = GenerateCorrespondenceCache(o, out, nullptr, &err);
  ASSERT_TRUE(first) << err;
  EXPECT_EQ(first->processed, 6);
  EXPECT_EQ(first->cache_pairs, 6);
  EXPECT_FALSE(fs::exists(out + ".parts"));
  const auto again = GenerateCorrespondenceCache(o, out, nullptr, &err);
  ASSERT_TRUE(again) << err;
  EXPECT_EQ(again->already_done, 6);
  EXPECT_EQ(again->processed, 0);
  EXPECT_EQ(again->cache_pairs, 6);

  // A run killed after its first part (the throw stands in for the kill), then resumed: the same
  // rows as the run that was not killed.
  o.num_threads = 1;
  const std::string killed = (d / "k.h5").string();
  auto die = [](int done, int, const std::string&) {
    if (done == 2) throw std::runtime_error("killed");
  };
  EXPECT_THROW(GenerateCorrespondenceCache(o, killed, die, &err), std::runtime_error);
  const auto resumed = GenerateCorrespondenceCache(o, killed, nullptr, &err);
  ASSERT_TRUE(resumed) << err;
  EXPECT_EQ(resumed->already_done, 2);
  EXPECT_EQ(resumed->processed, 4);
  const auto a = TrainingCacheReader::Open(out, &err), b = TrainingCacheReader::Open(killed, &err);
  ASSERT_TRUE(a && b) << err;
  ASSERT_EQ(b->size(), 6);
  EXPECT_EQ(b->Indices(), (std::vector<int64_t>{0, 1, 2, 3, 4, 5}));
  for (int64_t i = 0; i < 6; ++i) {
    const auto pa = a->Read(i, &err), pb = b->Read(i, &err);
    ASSERT_TRUE(pa && pb) << err;
    EXPECT_EQ(pa->image1, pb->image1);
    EXPECT_EQ(pa->theta_g, pb->theta_g);
    EXPECT_EQ(pa->px, pb->px);
    EXPECT_EQ(pa->image0, "corr/" + std::to_string(CorrespondenceSampleSeed(3, i)) + "/0");
  }
}

}  // namespace
}  // namespace uafusion
