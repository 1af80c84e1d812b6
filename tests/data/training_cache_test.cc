#include "uafusion/data/training_cache.h"

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "render_util.h"
#include "test_util.h"
#include "uafusion/data/prepare_cache.h"
#include "uafusion/io/hdf5_file.h"

namespace uafusion {
namespace {

namespace fs = std::filesystem;

fs::path Dir(const std::string& name) { return testing::FreshTestDir("cache_test", name); }

CachedPair MakePair(int64_t index, int n_matches) {
  CachedPair p;
  p.index = index;
  p.image0 = "a" + std::to_string(index) + ".png";
  p.image1 = "b.png";
  p.status = static_cast<GeometricStatus>(index % 2);
  p.net_image0 = cv::Mat(12, 16, CV_8UC3, cv::Scalar(1, 2, index));
  p.net_image1 = cv::Mat(12, 16, CV_8UC3, cv::Scalar(4, 5, 6));
  p.net_image1.at<cv::Vec3b>(3, 7) = cv::Vec3b(200, 100, 50);
  for (int i = 0; i < 5; ++i) {
    p.theta_g[i] = 0.1 * i + index;
    p.lambda_g[i] = p.geometry_ok() ? 1e3 * (i + 1) : 0.0;
    p.theta_gt[i] = -0.1 * i;
    p.covariance_g(i, (i + 1) % 5) = 0.01 * i;
  }
  p.cam1_from_cam0(0, 3) = 0.5;
  p.cam1_from_cam0(1, 2) = 0.25;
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

void ExpectSameCamera(const Camera& a, const Camera& b) {
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.fy, b.fy);
  EXPECT_EQ(a.cx, b.cx);
  EXPECT_EQ(a.cy, b.cy);
}

void ExpectSame(const CachedPair& a, const CachedPair& b) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.image0, b.image0);
  EXPECT_EQ(a.image1, b.image1);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(cv::norm(a.net_image0, b.net_image0, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.net_image1, b.net_image1, cv::NORM_INF), 0.0);
  EXPECT_EQ(a.theta_g, b.theta_g);
  EXPECT_EQ(a.lambda_g, b.lambda_g);
  EXPECT_EQ(a.covariance_g, b.covariance_g);
  EXPECT_EQ(a.theta_gt, b.theta_gt);
  EXPECT_EQ(a.cam1_from_cam0, b.cam1_from_cam0);
  ExpectSameCamera(a.camera0, b.camera0);
  ExpectSameCamera(a.camera1, b.camera1);
  ExpectSameCamera(a.net_camera0, b.net_camera0);
  ExpectSameCamera(a.net_camera1, b.net_camera1);
  ASSERT_EQ(a.px.size(), b.px.size());
  for (size_t i = 0; i < a.px.size(); ++i) {
    EXPECT_EQ(a.px[i], b.px[i]);
    EXPECT_EQ(a.normalized[i], b.normalized[i]);
  }
  EXPECT_EQ(a.inlier, b.inlier);
  EXPECT_EQ(a.score, b.score);
  EXPECT_EQ(a.report, b.report);
}

// ExpectSame's verdict without failing the test.
bool IsSame(const CachedPair& a, const CachedPair& b) {
  ::testing::TestPartResultArray failures;
  {
    const ::testing::ScopedFakeTestPartResultReporter reporter(
        ::testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD, &failures);
    ExpectSame(a, b);
  }
  return failures.size() == 0;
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

// On a disk that fills up (a 1 MiB tmpfs, where this runs as root; skipped elsewhere), a cache
// whose every Append and Close succeeded opens whole. HDF5 keeps the datasets' headers in its
// metadata cache until the file is flushed, so the disk may be found full only at Close: a
// Close that ignored it left a cache without datasets (seen once in CI, as prepare's merge
// error "training cache is missing datasets").
TEST(TrainingCache, AWriteOnAFullDiskFailsAtAppendOrCloseOrLeavesAWholeFile) {
  const fs::path tiny = Dir("full_disk") / "mnt";
  fs::create_directories(tiny);
  const std::string mount = "mount -t tmpfs -o size=1m tmpfs '" + tiny.string() + "' 2>/dev/null";
  if (geteuid() != 0 || std::system(mount.c_str()) != 0) GTEST_SKIP() << "cannot mount a tmpfs";
  int failed = 0, tried = 0;
  for (int rows = 1; rows <= 100; rows += 9, ++tried) {
    const fs::path path = tiny / ("c" + std::to_string(rows) + ".h5");
    std::string err;
    auto w = TrainingCacheWriter::Create(path, 16, 12, "unit", 0, &err);
    bool ok = w.has_value();
    for (int i = 0; ok && i < rows; ++i) ok = w->Append(MakePair(i, 300));
    if (w) ok = w->Close() && ok;
    failed += !ok;
    if (ok) {
      const auto r = TrainingCacheReader::Open(path, &err);
      ASSERT_TRUE(r) << rows << " rows: " << err;
      EXPECT_EQ(r->size(), rows);
    }
    fs::remove(path);  // each size starts on the same free space
  }
  EXPECT_EQ(std::system(("umount '" + tiny.string() + "'").c_str()), 0);
  EXPECT_GT(failed, 0) << "the disk never filled: the test checked nothing";
  EXPECT_LT(failed, tried) << "no cache fitted: the test checked nothing";
}

// The HDF5 class of a schema element, and its size in bytes.
std::pair<H5T_class_t, size_t> TypeOf(CacheElement e) {
  switch (e) {
    case CacheElement::kUint8:
      return {H5T_INTEGER, 1};
    case CacheElement::kInt32:
      return {H5T_INTEGER, 4};
    case CacheElement::kInt64:
      return {H5T_INTEGER, 8};
    case CacheElement::kFloat32:
      return {H5T_FLOAT, 4};
    case CacheElement::kFloat64:
      return {H5T_FLOAT, 8};
  }
  return {H5T_NO_CLASS, 0};
}

TEST(TrainingCache, EveryDatasetOfTheSchemaIsWrittenAsDeclaredAndReadBack) {
  const fs::path path = Dir("schema") / "c.h5";
  std::string err;
  const std::vector<CachedPair> pairs = {MakePair(7, 5), MakePair(8, 3), MakePair(9, 0)};
  {
    auto w = TrainingCacheWriter::Create(path, 16, 12, "unit", 4, &err);
    ASSERT_TRUE(w) << err;
    for (const CachedPair& p : pairs) ASSERT_TRUE(w->Append(p));
  }
  const std::vector<CacheDataset> schema = TrainingCacheSchema(16, 12);
  ASSERT_EQ(schema.size(), 21u);
  {
    const h5::Handle f = h5::OpenFile(path, false);
    for (const CacheDataset& d : schema) {
      const h5::Handle ds = h5::OpenDataset(f.get(), d.name);
      ASSERT_TRUE(ds.valid()) << d.name;
      EXPECT_EQ(h5::NumRows(ds.get()), d.per_match ? 8u : 3u) << d.name;
      const std::vector<hsize_t> row_shape(d.row_shape.begin(), d.row_shape.end());
      EXPECT_EQ(h5::RowShape(ds.get()), row_shape) << d.name;
      const h5::Handle type(H5Dget_type(ds.get()), H5Tclose);
      const auto [type_class, size] = TypeOf(d.element);
      EXPECT_EQ(H5Tget_class(type.get()), type_class) << d.name;
      EXPECT_EQ(H5Tget_size(type.get()), size) << d.name;
      const h5::Handle plist(H5Dget_create_plist(ds.get()), H5Pclose);
      std::vector<hsize_t> chunk(1 + row_shape.size());
      ASSERT_EQ(H5Pget_chunk(plist.get(), int(chunk.size()), chunk.data()), int(chunk.size()));
      EXPECT_EQ(chunk[0], d.chunk_rows) << d.name;
      // shuffle and deflate where deflated, then Fletcher-32 on every chunk, last on write.
      const int filters = H5Pget_nfilters(plist.get());
      EXPECT_EQ(filters, d.deflated ? 3 : 1) << d.name;
      unsigned flags = 0, config = 0;
      size_t n = 0;
      EXPECT_EQ(H5Pget_filter2(plist.get(), filters - 1, &flags, &n, nullptr, 0, nullptr, &config),
                H5Z_FILTER_FLETCHER32)
          << d.name;
    }
    EXPECT_EQ(h5::SuperblockVersion(path), 3);  // metadata checksums
    std::vector<hsize_t> images{2, 12, 16, 3};
    EXPECT_EQ(h5::RowShape(h5::OpenDataset(f.get(), "images").get()), images);
    // No variable-length string anywhere (libhdf5 1.10 crashes reading a damaged one from the
    // global heap, as the fuzz target found): the file's string attributes are fixed-length.
    for (const char* a : {"format", "source", "metadata_sha256"}) {
      const h5::Handle attr(H5Aopen(f.get(), a, H5P_DEFAULT), H5Aclose);
      ASSERT_TRUE(attr.valid()) << a;
      const h5::Handle type(H5Aget_type(attr.get()), H5Tclose);
      EXPECT_EQ(H5Tget_class(type.get()), H5T_STRING) << a;
      EXPECT_EQ(H5Tis_variable_str(type.get()), 0) << a;
    }
  }
  // Each field of a row lives in one dataset: every field back means every dataset read.
  const auto r = TrainingCacheReader::Open(path, &err);
  ASSERT_TRUE(r) << err;
  ASSERT_EQ(r->size(), 3);
  for (int i = 0; i < 3; ++i) {
    const auto p = r->Read(i, &err);
    ASSERT_TRUE(p) << err;
    ExpectSame(*p, pairs[i]);
  }
}

TEST(TrainingCache, StatusIsAGeometricStatusStoredAsItsInt32) {
  const fs::path path = Dir("status") / "c.h5";
  const std::vector<GeometricStatus> all = {
      GeometricStatus::kSuccess, GeometricStatus::kTooFewMatches, GeometricStatus::kRansacFailed,
      GeometricStatus::kTooFewInliers, GeometricStatus::kBaNotConverged};
  std::string err;
  {
    auto w = TrainingCacheWriter::Create(path, 16, 12, "", 0, &err);
    ASSERT_TRUE(w) << err;
    for (size_t i = 0; i < all.size(); ++i) {
      CachedPair p = MakePair(static_cast<int64_t>(i), 1);
      p.status = all[i];
      ASSERT_TRUE(w->Append(p));
    }
  }
  {
    const h5::Handle f = h5::OpenFile(path, false);
    std::vector<int32_t> stored(all.size());
    ASSERT_TRUE(h5::ReadRows(h5::OpenDataset(f.get(), "pairs/status").get(), 0, stored.size(),
                             stored.data()));
    EXPECT_EQ(stored, (std::vector<int32_t>{0, 1, 2, 3, 4}));
  }
  const auto r = TrainingCacheReader::Open(path, &err);
  ASSERT_TRUE(r) << err;
  for (size_t i = 0; i < all.size(); ++i) {
    const auto p = r->Read(static_cast<int64_t>(i), &err);
    ASSERT_TRUE(p) << err;
    EXPECT_EQ(p->status, all[i]) << i;
    EXPECT_EQ(p->geometry_ok(), i == 0) << i;
  }
}

TEST(TrainingCache, ReportRowHoldsTheColumnsOfTheSolverResult) {
  GeometricPoseResult g;
  g.num_matches = 100;
  g.num_ransac_inliers = 80;
  g.num_inliers = 70;
  g.reselect_rounds = 3;
  g.ba_report.iterations = 12;
  g.ba_report.converged = true;
  g.ba_report.final_cost = 1.5;
  g.ba_report.final_rms_px = 0.75;
  g.inlier_sigma_px = 0.5;
  g.h_ratio = 0.25;
  g.median_parallax_deg = 4.5;
  g.configuration = TwoViewConfiguration::kPlanar;
  g.uncertainty.condition_number = 1e4;
  g.uncertainty.points_ill_conditioned = true;
  g.uncertainty.rank_deficient = true;
  const ReportRow row = MakeReportRow(g);
  const ReportRow expected = {100, 80, 70, 3, 12, 1, 1.5, 0.75, 0.5, 0.25, 4.5, 1, 1e4, 6};
  EXPECT_EQ(row, expected);
  std::vector<std::string> names;
  for (const ReportColumn& c : kReportColumns) names.push_back(c.name);
  EXPECT_EQ(names.front(), "num_matches");
  EXPECT_EQ(names.back(), "flags");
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
  // Concatenated, the same rows twice are different pairs, numbered in input order.
  ASSERT_TRUE(MergeTrainingCaches({d / "s0.h5", d / "s0.h5"}, d / "cat.h5", 1, &err, true)) << err;
  const auto c = TrainingCacheReader::Open(d / "cat.h5", &err);
  EXPECT_EQ(c->Indices(), (std::vector<int64_t>{0, 1, 2, 3}));
  CachedPair expected = MakePair(3, 2);  // s0's first row, again at position 2
  expected.index = 2;
  ExpectSame(*c->Read(2, &err), expected);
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
  // Metadata edited or damaged behind the checksum: the source, then a claimed size.
  {
    auto w = TrainingCacheWriter::Create(d / "m.h5", 16, 12, "rendered", 0, &err);
    w->Append(MakePair(0, 1));
  }
  ASSERT_TRUE(TrainingCacheReader::Open(d / "m.h5", &err)) << err;
  {
    const h5::Handle f = h5::OpenFile(d / "m.h5", true);
    h5::WriteStringAttribute(f.get(), "source", "something else");
  }
  EXPECT_FALSE(TrainingCacheReader::Open(d / "m.h5", &err));
  EXPECT_NE(err.find("checksum mismatch (metadata_sha256)"), std::string::npos) << err;
  {
    auto w = TrainingCacheWriter::Create(d / "n.h5", 16, 12, "rendered", 0, &err);
    w->Append(MakePair(0, 1));
  }
  {
    const h5::Handle f = h5::OpenFile(d / "n.h5", true);
    ASSERT_GE(H5Adelete(f.get(), "metadata_sha256"), 0);
  }
  EXPECT_FALSE(TrainingCacheReader::Open(d / "n.h5", &err));  // no checksum is no cache
  EXPECT_NE(err.find("checksum mismatch (metadata_sha256)"), std::string::npos) << err;
  {
    const h5::Handle f = h5::OpenFile(d / "m.h5", true);
    h5::WriteIntAttribute(f.get(), "width", {int64_t(1) << 40});
  }
  EXPECT_FALSE(TrainingCacheReader::Open(d / "m.h5", &err));
  EXPECT_NE(err.find("width/height outside [8, 4096]"), std::string::npos) << err;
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

// Every byte that libhdf5 parses or returns is under a checksum: a byte damaged anywhere in the
// file makes the open or a row's read fail, or it was a byte no read uses, and the rows come back
// whole. Never other rows without an error (a version-2 cache, without checksums, gave other rows
// for some of these bytes and refused fewer than 100: most of its bytes went unchecked).
TEST(TrainingCache, ADamagedByteIsARefusalOrAnUnusedByteNeverOtherRows) {
  const fs::path d = Dir("flip");
  const std::vector<CachedPair> pairs = {MakePair(0, 40), MakePair(1, 25)};
  std::string err;
  {
    auto w = TrainingCacheWriter::Create(d / "c.h5", 16, 12, "unit", 1, &err);
    ASSERT_TRUE(w) << err;
    for (const CachedPair& p : pairs) ASSERT_TRUE(w->Append(p));
  }
  std::ifstream in(d / "c.h5", std::ios::binary);
  const std::string whole((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<size_t> at(0, whole.size() - 1);
  int refused = 0, unchanged = 0;
  std::vector<size_t> other_rows;
  for (int k = 0; k < 400; ++k) {
    std::string damaged = whole;
    const size_t i = at(rng);
    damaged[i] = static_cast<char>(damaged[i] ^ 0x5a);
    std::ofstream(d / "damaged.h5", std::ios::binary | std::ios::trunc) << damaged;
    const auto r = TrainingCacheReader::Open(d / "damaged.h5", &err);
    bool read = r.has_value(), same = read && r->size() == 2;
    for (int64_t row = 0; read && same && row < 2; ++row) {
      const auto p = r->Read(row, &err);
      read = p.has_value();
      same = read && IsSame(*p, pairs[row]);
    }
    if (!read)
      ++refused;
    else if (same)
      ++unchanged;
    else
      other_rows.push_back(i);
  }
  EXPECT_TRUE(other_rows.empty()) << other_rows.size() << " damaged bytes gave other rows, the "
                                  << "first at offset " << other_rows.front();
  EXPECT_GT(refused, 100) << unchanged << " unchanged";
}

// The fuzz target's file that made libhdf5 1.10 read past a heap buffer (in H5VM_memcpyvv, under
// H5Dread of a damaged deflated chunk) is a version-2 cache without checksums: refused from its
// first bytes, before libhdf5 parses it (under AddressSanitizer, reading it was the fault).
TEST(TrainingCache, TheCacheThatMadeLibhdf5OverReadIsRefusedBeforeLibhdf5ParsesIt) {
  const std::string path = std::string(UAFUSION_TEST_DATA) + "/libhdf5_overread_cache_v2.h5";
  ASSERT_EQ(h5::SuperblockVersion(path), 0);
  std::string err;
  const auto r = TrainingCacheReader::Open(path, &err);
  for (int64_t row = 0; r && row < r->size(); ++row) r->Read(row, &err);
  EXPECT_FALSE(r.has_value());
  EXPECT_NE(err.find("its HDF5 format carries no checksums"), std::string::npos) << err;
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
  EXPECT_NE(flat->status, GeometricStatus::kSuccess);
  EXPECT_EQ(flat->lambda_g, PoseVector::Zero());
  const auto good = a->Read(0, &err);
  EXPECT_EQ(good->status, GeometricStatus::kSuccess);
  EXPECT_GT(good->lambda_g.minCoeff(), 0.0);
  EXPECT_GT(good->px.size(), 20u);
  EXPECT_EQ(good->net_image0.cols, 64);
  EXPECT_NEAR(good->net_camera0.fx, good->camera0.fx * 64.0 / 256.0, 1e-9);
  // theta_gt matches the rendered pose.
  EXPECT_LT((PoseFromTheta(good->theta_gt).R - PoseFromTheta(good->theta_g).R).norm(), 0.05);
}

// A pair the cache cannot hold (an image name longer than it stores) is one pair not made, with
// its reason, and the run goes on; it threw out of the writer before. An --out that is not a
// regular file is refused before any pair is solved, and no OUT.parts/ is made beside it.
TEST(PrepareCache, AnUncacheableNameIsAPairNotMadeAndADeviceOutIsRefused) {
  const fs::path d = Dir("uncacheable");
  std::string err;
  auto pairs = ReadPairsFile(WritePairs(d), &err);
  ASSERT_TRUE(pairs) << err;
  // The same image under a longer name (a folder of "./" segments), so that it still reads.
  std::string dots;
  while (dots.size() <= kMaxCachedNameBytes) dots += "./";
  (*pairs)[1].image0 = (d / dots).string() + fs::path((*pairs)[1].image0).filename().string();
  ASSERT_TRUE(fs::exists((*pairs)[1].image0));
  PrepareOptions o;
  o.width = 64;
  o.height = 48;
  o.num_threads = 1;
  const auto r = PrepareCache(*pairs, (d / "c.h5").string(), o, nullptr, &err);
  ASSERT_TRUE(r) << err;
  EXPECT_EQ(r->processed, 4);
  EXPECT_EQ(r->image_errors, 1);
  EXPECT_NE(r->first_image_error.find("a cache stores 1024 at most"), std::string::npos)
      << r->first_image_error;

  fs::create_directories(d / "folder");
  EXPECT_FALSE(PrepareCache(*pairs, (d / "folder").string(), o, nullptr, &err));
  EXPECT_NE(err.find("not a regular file"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(d / "folder.parts"));
}

}  // namespace
}  // namespace uafusion
