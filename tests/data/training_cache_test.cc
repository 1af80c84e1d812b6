#include "uafusion/data/training_cache.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "render_util.h"
#include "uafusion/data/prepare_cache.h"
#include "uafusion/io/hdf5_file.h"

namespace uafusion {
namespace {

namespace fs = std::filesystem;

fs::path Dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("uafusion_cache_test_" + std::to_string(getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

CachedPair MakePair(int64_t index, int n_matches) {
  CachedPair p;
  p.index = index;
  p.image0 = "a" + std::to_string(index) + ".png";
  p.image1 = "b.png";
  p.status = index % 2;
  p.net_image0 = cv::Mat(12, 16, CV_8UC3, cv::Scalar(1, 2, index));
  p.net_image1 = cv::Mat(12, 16, CV_8UC3, cv::Scalar(4, 5, 6));
  p.net_image1.at<cv::Vec3b>(3, 7) = cv::Vec3b(200, 100, 50);
  for (int i = 0; i < 5; ++i) {
    p.theta_g[i] = 0.1 * i + index;
    p.lambda_g[i] = p.status ? 0.0 : 1e3 * (i + 1);
    p.theta_gt[i] = -0.1 * i;
    p.covariance_g(i, (i + 1) % 5) = 0.01 * i;
  }
  p.T_0to1(0, 3) = 0.5;
  p.T_0to1(1, 2) = 0.25;
  p.camera0 = {500, 501, 320, 240};
  p.camera1 = {502, 503, 321, 241};
  p.net_camera0 = {200, 201, 127.5, 95.5};
  p.net_camera1 = {202, 203, 128, 96};
  for (int i = 0; i < n_matches; ++i) {
    p.px.emplace_back(i, i + 1, i + 2, i + 3);
    p.normalized.emplace_back(0.1f * i, 0.2f, 0.3f, 0.4f);
    p.inlier.push_back(i % 3 == 0);
    p.score.push_back(0.5f + i);
  }
  for (int i = 0; i < kNumReportColumns; ++i) p.report[i] = i * index;
  return p;
}

void ExpectSame(const CachedPair& a, const CachedPair& b) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.image0, b.image0);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(cv::norm(a.net_image0, b.net_image0, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.net_image1, b.net_image1, cv::NORM_INF), 0.0);
  EXPECT_EQ(a.theta_g, b.theta_g);
  EXPECT_EQ(a.lambda_g, b.lambda_g);
  EXPECT_EQ(a.covariance_g, b.covariance_g);
  EXPECT_EQ(a.theta_gt, b.theta_gt);
  EXPECT_EQ(a.T_0to1, b.T_0to1);
  EXPECT_EQ(a.camera1.cy, b.camera1.cy);
  EXPECT_EQ(a.net_camera0.cx, b.net_camera0.cx);
  ASSERT_EQ(a.px.size(), b.px.size());
  for (size_t i = 0; i < a.px.size(); ++i) {
    EXPECT_EQ(a.px[i], b.px[i]);
    EXPECT_EQ(a.normalized[i], b.normalized[i]);
  }
  EXPECT_EQ(a.inlier, b.inlier);
  EXPECT_EQ(a.score, b.score);
  EXPECT_EQ(a.report, b.report);
}

TEST(TrainingCache, WriteReadRoundTripOnePairAtATime) {
  const fs::path path = Dir("rt") / "c.h5";
  std::string err;
  {
    auto w = TrainingCacheWriter::Create(path, 16, 12, "unit", 1, &err);
    ASSERT_TRUE(w) << err;
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(w->Append(MakePair(10 + i, i == 1 ? 0 : 7 + i)));
    EXPECT_THROW(w->Append(CachedPair()), std::invalid_argument);  // wrong image size
  }
  const auto r = TrainingCacheReader::Open(path, &err);
  ASSERT_TRUE(r) << err;
  EXPECT_EQ(r->size(), 3);
  EXPECT_EQ(r->source(), "unit");
  EXPECT_EQ(r->Indices(), (std::vector<int64_t>{10, 11, 12}));
  for (int i : {2, 0, 1}) {  // any order: each row is read alone
    const auto p = r->Read(i, &err);
    ASSERT_TRUE(p) << err;
    ExpectSame(*p, MakePair(10 + i, i == 1 ? 0 : 7 + i));
  }
}

TEST(TrainingCache, MergeSortsByIndexAndRefusesOverlap) {
  const fs::path d = Dir("merge");
  std::string err;
  for (int s = 0; s < 2; ++s) {
    auto w =
        TrainingCacheWriter::Create(d / ("s" + std::to_string(s) + ".h5"), 16, 12, "", 0, &err);
    for (int i = 3 - s; i >= 0; i -= 2) ASSERT_TRUE(w->Append(MakePair(i, 2)));
  }
  const auto n = MergeTrainingCaches({d / "s0.h5", d / "s1.h5"}, d / "all.h5", 1, &err);
  ASSERT_TRUE(n) << err;
  EXPECT_EQ(*n, 4);
  const auto r = TrainingCacheReader::Open(d / "all.h5", &err);
  EXPECT_EQ(r->Indices(), (std::vector<int64_t>{0, 1, 2, 3}));
  ExpectSame(*r->Read(2, &err), MakePair(2, 2));
  EXPECT_FALSE(MergeTrainingCaches({d / "s0.h5", d / "s0.h5"}, d / "dup.h5", 1, &err));
  EXPECT_NE(err.find("pair 1 is in both"), std::string::npos) << err;
}

TEST(TrainingCache, DamagedOrForeignFilesGetAMessage) {
  const fs::path d = Dir("bad");
  std::string err;
  std::ofstream(d / "text.h5") << "not hdf5";
  EXPECT_FALSE(TrainingCacheReader::Open(d / "text.h5", &err));
  EXPECT_NE(err.find("not a readable HDF5 file"), std::string::npos) << err;
  { h5::CreateFile(d / "other.h5"); }
  EXPECT_FALSE(TrainingCacheReader::Open(d / "other.h5", &err));
  EXPECT_NE(err.find("not a uafusion training cache"), std::string::npos) << err;
  {
    auto w = TrainingCacheWriter::Create(d / "v.h5", 16, 12, "", 0, &err);
    w->Append(MakePair(0, 1));
  }
  {
    const h5::Handle f = h5::OpenFile(d / "v.h5", true);
    h5::WriteIntAttribute(f.get(), "version", {99});
  }
  EXPECT_FALSE(TrainingCacheReader::Open(d / "v.h5", &err));
  EXPECT_NE(err.find("version 99"), std::string::npos) << err;
  // A file cut short, as after a crash while copying.
  {
    auto w = TrainingCacheWriter::Create(d / "t.h5", 16, 12, "", 0, &err);
    for (int i = 0; i < 4; ++i) w->Append(MakePair(i, 50));
  }
  fs::resize_file(d / "t.h5", fs::file_size(d / "t.h5") / 3);
  const auto t = TrainingCacheReader::Open(d / "t.h5", &err);
  if (t) {
    bool any_failed = false;
    for (int64_t i = 0; i < t->size(); ++i) any_failed |= !t->Read(i, &err);
    EXPECT_TRUE(any_failed);
  }
  EXPECT_FALSE(err.empty());
}

// Four rendered pairs and one that cannot succeed (a flat image), as a pairs file.
std::string WritePairs(const fs::path& d) {
  std::ofstream out(d / "pairs.txt");
  for (int i = 0; i < 5; ++i) {
    const auto p =
        testing::RenderPresetPair(ScenePreset::kIndoor, CameraMotion::kGeneral, 40 + i, 256, 192);
    cv::Mat a = p.view0.image, b = p.view1.image;
    if (i == 3) a = b = cv::Mat(192, 256, CV_8UC3, cv::Scalar(90, 90, 90));
    const std::string n0 = "p" + std::to_string(i) + "_0.png",
                      n1 = "p" + std::to_string(i) + "_1.png";
    cv::imwrite((d / n0).string(), a);
    cv::imwrite((d / n1).string(), b);
    out << n0 << " " << n1 << " 0 0";
    const Camera& c = p.camera;
    for (int k = 0; k < 2; ++k)
      out << " " << c.fx << " 0 " << c.cx << " 0 " << c.fy << " " << c.cy << " 0 0 1";
    out.precision(17);
    for (int r = 0; r < 3; ++r)
      out << " " << p.cam1_from_cam0.R(r, 0) << " " << p.cam1_from_cam0.R(r, 1) << " "
          << p.cam1_from_cam0.R(r, 2) << " " << p.t_metric[r];
    out << " 0 0 0 1\n";
  }
  return (d / "pairs.txt").string();
}

TEST(PrepareCache, KilledRunResumesAndShardsMergeToTheSameCache) {
  const fs::path d = Dir("prepare");
  std::string err;
  const auto pairs = ReadPairsFile(WritePairs(d), &err);
  ASSERT_TRUE(pairs) << err;
  PrepareOptions o;
  o.width = 64;
  o.height = 48;
  o.num_threads = 1;
  const auto full = PrepareCache(*pairs, (d / "full.h5").string(), o, nullptr, &err);
  ASSERT_TRUE(full) << err;
  EXPECT_EQ(full->processed, 5);
  EXPECT_EQ(full->geometry_failed, 1);
  EXPECT_FALSE(fs::exists(d / "full.h5.parts"));

  // A run that dies after two pairs (the exception stands in for a kill), then a second run.
  auto die = [](int done, int, const std::string&) {
    if (done == 2) throw std::runtime_error("killed");
  };
  EXPECT_THROW(PrepareCache(*pairs, (d / "resumed.h5").string(), o, die, &err), std::runtime_error);
  const auto resumed = PrepareCache(*pairs, (d / "resumed.h5").string(), o, nullptr, &err);
  ASSERT_TRUE(resumed) << err;
  EXPECT_EQ(resumed->already_done, 2);
  EXPECT_EQ(resumed->processed, 3);

  o.num_shards = 2;
  for (o.shard = 0; o.shard < 2; ++o.shard)
    ASSERT_TRUE(PrepareCache(*pairs, (d / ("shard" + std::to_string(o.shard) + ".h5")).string(), o,
                             nullptr, &err))
        << err;
  ASSERT_TRUE(MergeTrainingCaches({d / "shard1.h5", d / "shard0.h5"}, d / "merged.h5", 1, &err));

  const auto a = TrainingCacheReader::Open(d / "full.h5", &err);
  for (const char* other : {"resumed.h5", "merged.h5"}) {
    const auto b = TrainingCacheReader::Open(d / other, &err);
    ASSERT_TRUE(b) << err;
    ASSERT_EQ(b->size(), 5) << other;
    for (int i = 0; i < 5; ++i) ExpectSame(*a->Read(i, &err), *b->Read(i, &err));
  }
  // The flat pair is kept, flagged, with no geometric information.
  const auto flat = a->Read(3, &err);
  EXPECT_NE(flat->status, 0);
  EXPECT_EQ(flat->lambda_g, PoseVector::Zero());
  const auto good = a->Read(0, &err);
  EXPECT_EQ(good->status, 0);
  EXPECT_GT(good->lambda_g.minCoeff(), 0.0);
  EXPECT_GT(good->px.size(), 20u);
  EXPECT_EQ(good->net_image0.cols, 64);
  EXPECT_NEAR(good->net_camera0.fx, good->camera0.fx * 64.0 / 256.0, 1e-9);
  // theta_gt matches the rendered pose.
  EXPECT_LT((PoseFromTheta(good->theta_gt).R - PoseFromTheta(good->theta_g).R).norm(), 0.05);
}

}  // namespace
}  // namespace uafusion
