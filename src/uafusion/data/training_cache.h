// The training cache: the front end and the geometric solver run once per pair, stored in one
// HDF5 file that h5py opens as it is and that is read a pair at a time (chunked by pair).
//
//   attributes  format = "uafusion-training-cache", version, width, height (the network's
//               image size), source, metadata_sha256 (of the others and the schema); the
//               strings are fixed-length, so nothing in the file is read through HDF5's global
//               heap (whose reader libhdf5 1.10 does not bounds-check on damaged files)
//   images               uint8   [N, 2, H, W, 3]  both views, RGB, resized to W x H
//   pairs/index          int64   [N]        position of the pair in the source list
//   pairs/image0, image1 uint8   [N, 1024]  source image names, UTF-8, NUL-padded
//   pairs/status         int32   [N]        GeometricStatus: 0 geometry succeeded, else 1..4
//   pairs/theta_g        float64 [N, 5]     geometric (alpha, beta, yaw, pitch, roll), radians
//   pairs/lambda_g       float64 [N, 5]     its inverse variances, 1/rad^2; 0 where status != 0
//   pairs/covariance_g   float64 [N, 5, 5]
//   pairs/theta_gt       float64 [N, 5]     ground truth, same convention
//   pairs/T_0to1         float64 [N, 4, 4]  ground truth cam1_from_cam0 (x1 = R x0 + t)
//   pairs/K0, K1         float64 [N, 4]     fx fy cx cy of the images the keypoints are in
//   pairs/K0_net, K1_net float64 [N, 4]     the same for the W x H images
//   pairs/match_offset   int64   [N]        first row of the pair's matches
//   pairs/match_count    int32   [N]
//   pairs/report         float64 [N, 14]    the RANSAC/BA report, columns in kReportColumns
//   matches/px           float32 [M, 4]     x0 y0 x1 y1 in pixels
//   matches/normalized   float32 [M, 4]     the same, K-normalized (K^-1 x)
//   matches/inlier       uint8   [M]        final geometric inlier
//   matches/score        float32 [M]        matcher confidence
//
// TrainingCacheSchema() is this table in code: the writer creates and appends, the reader opens,
// checks and reads, and so the merge copies, through it alone.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/pipeline/geometric_pose.h"
#include "uafusion/pipeline/network_input.h"

namespace uafusion {

// 2: fixed-length names and attributes (1 had variable-length strings) and metadata_sha256.
// 3: the checksummed HDF5 format (h5::CreateFile's checksummed) and Fletcher-32 on every chunk,
//    so that libhdf5 checks every byte it parses or returns: a damaged cache is refused.
inline constexpr int kTrainingCacheVersion = 3;
// The longest image name a cache stores, bytes.
inline constexpr size_t kMaxCachedNameBytes = 1024;
// Whether a cache can store this image name: at most kMaxCachedNameBytes, no NUL. A longer one is
// refused rather than cut, since a cut name would name another file.
inline bool IsCacheableName(const std::string& name) {
  return name.size() <= kMaxCachedNameBytes && name.find('\0') == std::string::npos;
}

// ------------------------------------------------------------------------------------ schema

enum class CacheElement { kUint8, kInt32, kInt64, kFloat32, kFloat64 };

struct CacheDataset {
  const char* name;                 // path in the file
  CacheElement element;             // stored type
  std::vector<uint64_t> row_shape;  // the shape of one row, after the row dimension
  uint64_t chunk_rows;              // rows per HDF5 chunk
  bool deflated;                    // compressed at the cache's deflate level, else stored plain
  bool per_match;                   // one row a correspondence (matches/*), else one a pair
};

// Every dataset of a cache of width x height images, in the order they are created.
std::vector<CacheDataset> TrainingCacheSchema(int width, int height);

// pairs/report: the solver's report of a pair, one column a quantity of its GeometricPoseResult.
struct ReportColumn {
  const char* name;                             // in the dataset's "columns" attribute
  double (*value)(const GeometricPoseResult&);  // what the column holds
};
inline constexpr int kNumReportColumns = 14;
extern const std::array<ReportColumn, kNumReportColumns> kReportColumns;
using ReportRow = std::array<double, kNumReportColumns>;
ReportRow MakeReportRow(const GeometricPoseResult& solved);

// ------------------------------------------------------------------------------------- a row

// One pair: what the network reads (NetworkInput: images, normalized points, inlier flags,
// status, theta_g, lambda_g), and what training, the studies and the reports read besides.
struct CachedPair : NetworkInput {
  int64_t index = -1;                            // position of the pair in the source list
  std::string image0, image1;                    // source image names
  PoseMatrix covariance_g = PoseMatrix::Zero();  // of theta_g; 0 where geometry failed
  PoseVector theta_gt = PoseVector::Zero();      // ground truth, theta_g's convention
  Eigen::Matrix4d cam1_from_cam0 = Eigen::Matrix4d::Identity();  // ground truth, metric t
  Camera camera0, camera1;          // of the images the keypoints (px) are in
  std::vector<Eigen::Vector4f> px;  // x0 y0 x1 y1 in pixels, the rows of `normalized`
  std::vector<float> score;         // matcher confidence, one a match
  ReportRow report{};               // MakeReportRow of the solver's result
};

// The solver's part of a row, the same whatever the pairs come from (images, or generated
// correspondences): SetNetworkGeometry, camera0/camera1, covariance_g (0 where geometry failed),
// px, score (1 where the matches carry none) and report. matches are in pixels of the images
// whose intrinsics are camera0/camera1, as EstimateGeometricPose saw them.
void SetCachedSolution(const GeometricPoseResult& solved, const Correspondences& matches,
                       const Camera& camera0, const Camera& camera1, CachedPair* pair);

// The ground truth of a row: theta_gt = ThetaFromPose(unit), T_0to1 = [unit.R | t_metric].
void SetCachedGroundTruth(const RelativePose& unit, const Eigen::Vector3d& t_metric,
                          CachedPair* pair);

class TrainingCacheWriter {
 public:
  // nullopt with *error when the file cannot be created. deflate: 0 (none) to 9.
  static std::optional<TrainingCacheWriter> Create(const std::string& path, int width, int height,
                                                   const std::string& source, int deflate,
                                                   std::string* error);
  // Throws std::invalid_argument on images of the wrong size or inconsistent match arrays;
  // false on an HDF5 write failure.
  bool Append(const CachedPair& pair);
  // Flushes and closes the file; false when that failed (HDF5 holds the datasets' headers until
  // then, so a full disk may show only here). Closing twice is a no-op that returns true.
  bool Close();

  TrainingCacheWriter(TrainingCacheWriter&&) noexcept;
  TrainingCacheWriter& operator=(TrainingCacheWriter&&) noexcept;
  ~TrainingCacheWriter();

 private:
  struct Impl;
  explicit TrainingCacheWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class TrainingCacheReader {
 public:
  // nullopt with *error naming the file when it is not a cache of this version or is damaged.
  static std::optional<TrainingCacheReader> Open(const std::string& path, std::string* error);
  int64_t size() const;
  int width() const;
  int height() const;
  std::string source() const;
  std::vector<int64_t> Indices() const;  // pairs/index, all rows
  // Row i, read alone (one chunk of each dataset). nullopt with *error on a damaged file.
  std::optional<CachedPair> Read(int64_t row, std::string* error) const;

  TrainingCacheReader(TrainingCacheReader&&) noexcept;
  TrainingCacheReader& operator=(TrainingCacheReader&&) noexcept;
  ~TrainingCacheReader();

 private:
  struct Impl;
  explicit TrainingCacheReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// With concatenate, the inputs are different sources (e.g. one cache a data set): their rows
// follow one another in input order, renumbered 0, 1, ... instead of by their own indices.
// Streams the pairs of `inputs` into `output`, sorted by pair index, one pair in memory at a time,
// through output's temporary (util/atomic_file.h), so output is whole or absent. The inputs must
// share the image size; an index in two inputs is an error (overlapping shards). Returns the
// number of pairs written; nullopt with *error.
std::optional<int64_t> MergeTrainingCaches(const std::vector<std::string>& inputs,
                                           const std::string& output, int deflate,
                                           std::string* error, bool concatenate = false);

}  // namespace uafusion
