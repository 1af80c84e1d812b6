// The training cache: the front end and the geometric solver run once per pair, stored in one
// HDF5 file that h5py opens as it is and that is read a pair at a time (chunked by pair).
//
//   attributes  format = "uafusion-training-cache", version, width, height (the network's
//               image size), source
//   images               uint8   [N, 2, H, W, 3]  both views, RGB, resized to W x H
//   pairs/index          int64   [N]        position of the pair in the source list
//   pairs/image0, image1 string  [N]        source image names
//   pairs/status         int32   [N]        0: geometry succeeded; else GeometricStatus (1..4)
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
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion {

inline constexpr int kTrainingCacheVersion = 1;
inline constexpr int kNumReportColumns = 14;
inline constexpr std::array<const char*, kNumReportColumns> kReportColumns = {
    "num_matches",      "num_ransac_inliers",
    "num_inliers",      "reselect_rounds",
    "ba_iterations",    "ba_converged",
    "ba_final_cost",    "ba_final_rms_px",
    "inlier_sigma_px",  "h_ratio",
    "median_parallax",  "configuration",
    "condition_number", "flags"};  // flags: 1 ill_conditioned, 2 points_ill, 4 rank_deficient

struct CachedPair {
  int64_t index = -1;
  std::string image0, image1;
  int status = 0;
  cv::Mat net_image0, net_image1;  // CV_8UC3 RGB, width x height
  PoseVector theta_g = PoseVector::Zero(), lambda_g = PoseVector::Zero();
  PoseMatrix covariance_g = PoseMatrix::Zero();
  PoseVector theta_gt = PoseVector::Zero();
  Eigen::Matrix4d T_0to1 = Eigen::Matrix4d::Identity();
  Camera camera0, camera1, net_camera0, net_camera1;
  std::vector<Eigen::Vector4f> px, normalized;  // one row a match
  std::vector<uint8_t> inlier;
  std::vector<float> score;
  std::array<double, kNumReportColumns> report{};

  bool geometry_ok() const { return status == 0; }
};

class TrainingCacheWriter {
 public:
  // nullopt with *error when the file cannot be created. deflate: 0 (none) to 9.
  static std::optional<TrainingCacheWriter> Create(const std::string& path, int width, int height,
                                                   const std::string& source, int deflate,
                                                   std::string* error);
  // Throws std::invalid_argument on images of the wrong size or inconsistent match arrays;
  // false on an HDF5 write failure.
  bool Append(const CachedPair& pair);
  void Close();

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

// Streams the pairs of `inputs` into `output`, sorted by pair index, one pair in memory at a time.
// The inputs must share the image size; an index in two inputs is an error (overlapping shards).
// Returns the number of pairs written; nullopt with *error.
std::optional<int64_t> MergeTrainingCaches(const std::vector<std::string>& inputs,
                                           const std::string& output, int deflate,
                                           std::string* error);

}  // namespace uafusion
