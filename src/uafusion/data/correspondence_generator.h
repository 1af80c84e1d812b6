// Training data without images: seeded two-view problems drawn at the level of correspondences
// (scene, motion, intrinsics, noise, outliers and match count each drawn from a distribution),
// solved by the real geometric solver and written as training-cache rows with blank images. The
// network's point branch learns from hundreds of thousands of these on a few cores, where
// rendering and SIFT would take a second a pair.
//
// Per-sample metadata in the cache. The schema has no field for it, so a row's names carry it:
//   pairs/image0 = "corr/<seed>/0"
//   pairs/image1 = "corr/<seed>/1?motion=forward&fov=63.2&fov1=61.0&planar=0.40&noise=1.10
//                   &outliers=0.35&n=412"      (one line; CorrespondenceSampleQuery)
// <seed> is the sample's own seed: DrawCorrespondenceSample(options, seed) draws it again. fov and
// fov1 are the horizontal fields of view of cameras 0 and 1 (degrees), planar the share of the
// inliers on the dominant plane, noise the per-sample noise level (px), outliers the outlier share
// of the matches and n their number.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "uafusion/data/prepare_cache.h"
#include "uafusion/data/training_cache.h"
#include "uafusion/features/correspondences.h"
#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/pipeline/geometric_pose.h"
#include "uafusion/util/enum_strings.h"

namespace uafusion {

// How camera 1 moved from camera 0.
enum class CorrespondenceMotion {
  kHandheld,  // baseline in any direction, rotation about any axis up to max_handheld_rotation
  kForward,   // driving: baseline near the optical axis, a small yaw
  kOrbit,     // around the scene centre, still looking at it: baseline sideways, rotation with it
  kSideways,  // baseline along the image x axis, a small rotation
  kRotation,  // near-pure rotation: the baseline tiny against the depth
};
inline constexpr int kNumCorrespondenceMotions = 5;
inline constexpr EnumTable<CorrespondenceMotion, kNumCorrespondenceMotions>
    kCorrespondenceMotionNames = {{{CorrespondenceMotion::kHandheld, "handheld"},
                                   {CorrespondenceMotion::kForward, "forward"},
                                   {CorrespondenceMotion::kOrbit, "orbit"},
                                   {CorrespondenceMotion::kSideways, "sideways"},
                                   {CorrespondenceMotion::kRotation, "rotation"}}};
std::string ToString(CorrespondenceMotion motion);

// The distributions a sample is drawn from. Lengths are in units of the baseline (1) except for
// kRotation, whose baseline is a share of the near depth.
struct CorrespondenceSceneOptions {
  // ---- scene
  double general_scene_probability = 0.25;  // planar share 0 (no dominant plane): the general case
  double planar_scene_probability = 0.15;   // planar share 1: walls, floors, facades, documents
                                            // (the rest: share uniform in [0, 1])
  double min_near_depth = 1.5;    // nearest scene depth, baselines, drawn log-uniformly: 1.5 gives
                                  // ~35 deg of parallax (wide baseline) ...
  double max_near_depth = 40.0;   // ... 40 about 1.4 deg (a small step)
  double min_depth_ratio = 1.2;   // far / near depth, log-uniform: a shallow scene (an object) ...
  double max_depth_ratio = 10.0;  // ... to a deep one (a street)
  double max_clustered_share = 0.8;  // share of the points around texture clusters, uniform in
                                     // [0, this]: features bunch on textured patches
  int max_clusters = 8;              // clusters drawn in [1, this]
  double cluster_radius = 0.08;      // a cluster's standard deviation, share of the image diagonal
  // ---- motion
  std::array<double, kNumCorrespondenceMotions> motion_weights = {0.3, 0.2, 0.15, 0.15, 0.2};
  // relative frequency of each CorrespondenceMotion, in its order (not normalized)
  double max_handheld_rotation_deg = 20.0;  // handheld and kRotation: angle in [0, this], and at
                                            // most half the field of view, so the views overlap
  double max_forward_yaw_deg = 5.0;         // forward: yaw in [-this, this] (a turn of the road)
  double max_small_rotation_deg = 3.0;      // forward pitch/roll, sideways and orbit wobble
  double max_orbit_deg = 30.0;              // orbit: angle about the scene centre, at most
  double min_rotation_baseline = 0.001;     // kRotation: baseline / near depth, log-uniform in
  double max_rotation_baseline = 0.02;      // [min, max]: a camera turned on a tripod or in hand
  // ---- intrinsics
  double min_fov_deg = 20.0;   // horizontal field of view, uniform: telephoto ...
  double max_fov_deg = 100.0;  // ... to wide angle
  double focal_jitter = 0.15;  // camera 1's focal = camera 0's * (1 + U(-this, this)), kept in
                               // the fov range: a zoom or another unit of the same model
  double separate_camera_probability = 0.2;  // camera 1 another camera: own fov and image size
  double max_aspect_jitter = 0.02;           // fy = fx * (1 + U(-this, this)): non-square pixels
  double max_principal_offset = 0.05;        // principal point off centre, share of the size
  std::vector<std::pair<int, int>> image_sizes = {{640, 480},   {1280, 720}, {1920, 1080},
                                                  {1600, 1200}, {1241, 376}, {1024, 768},
                                                  {320, 240}};  // width, height: common cameras
  // ---- noise
  double min_noise_px = 0.3;  // per-sample level, px per coordinate, log-uniform: SIFT on sharp
  double max_noise_px = 2.0;  // images ... on blurred or large ones ([0, 0]: exact matches)
  double noise_spread = 0.5;  // per-point factor exp(spread * N(0, 1)), clamped to [1/3, 3]:
                              // keypoints at coarse scales are located worse
  // ---- outliers
  double min_outlier_ratio = 0.0;      // share of the matches that are wrong, uniform: clean ...
  double max_outlier_ratio = 0.7;      // ... to hard
  double max_structured_share = 0.5;   // of the outliers, share from repeated texture, uniform
                                       // in [0, this]; the rest are uniform random
  double min_repeat_period_px = 8.0;   // repeated texture: a group's fixed 2D offset in image 0,
  double max_repeat_period_px = 60.0;  // length uniform in [min, max] px
  int max_repeat_group = 30;           // matches sharing one offset, drawn in [4, this]
  // ---- matches
  int min_matches = 8;     // correspondences, drawn log-uniformly: a textureless pair ...
  int max_matches = 2000;  // ... to a rich one
  int max_redraws = 8;     // geometries drawn before giving up on full overlap (then the best
                           // one, with fewer matches)

  // Throws std::invalid_argument naming the field.
  void Check() const;
};

// One drawn problem: what was drawn, and the ground truth of every match.
struct CorrespondenceSample {
  uint64_t seed = 0;  // DrawCorrespondenceSample's seed
  CorrespondenceMotion motion = CorrespondenceMotion::kHandheld;
  double fov0_deg = 0.0, fov1_deg = 0.0;  // horizontal fields of view
  double planar_share = 0.0;              // drawn share of the inliers on the dominant plane
  double noise_px = 0.0;                  // per-sample noise level, px per coordinate
  double outlier_ratio = 0.0;             // outliers / matches, as made
  int num_matches = 0;                    // matches made
  int drawn_matches = 0;   // matches drawn: more than num_matches when the views barely meet
  int geometry_draws = 0;  // scene and motion drawn until the views met (at most max_redraws)
  double near_depth = 0.0, far_depth = 0.0;  // scene depth range in camera 0, metric
  Camera camera0, camera1;
  int width0 = 0, height0 = 0, width1 = 0, height1 = 0;  // image sizes, px
  RelativePose cam1_from_cam0;                           // ground truth, unit t
  Eigen::Vector3d t_metric = Eigen::Vector3d::Zero();    // ground-truth t at the points' scale
  Correspondences matches;              // noisy pixels, inliers and outliers shuffled, score 1
  std::vector<bool> is_inlier;          // ground-truth inlier mask
  std::vector<double> point_noise_px;   // per-coordinate noise sigma of each match (0: outlier)
  std::vector<Eigen::Vector3d> points;  // true 3D point of each inlier (camera 0), else zero
};

// Deterministic per seed (std::mt19937_64). Never throws for options that pass Check(): when the
// views do not overlap enough, the geometry is drawn again (max_redraws times), and at last the
// best one is kept with fewer matches. Every inlier projects, before noise, inside both images
// and in front of both cameras.
CorrespondenceSample DrawCorrespondenceSample(const CorrespondenceSceneOptions& options,
                                              uint64_t seed);

// "motion=...&fov=...&fov1=...&planar=...&noise=...&outliers=...&n=..." (see the top).
std::string CorrespondenceSampleQuery(const CorrespondenceSample& sample);

// A training-cache row of a sample and the solver's result on its matches: blank (grey 128)
// net_width x net_height images, the cameras scaled to them, the rest as CachedPairFromSolution
// (SetCachedSolution, SetCachedGroundTruth), the names as at the top, score 1.
CachedPair CachedPairFromSample(const CorrespondenceSample& sample,
                                const GeometricPoseResult& solved, int64_t index, int net_width,
                                int net_height);

// EstimateGeometricPose on the sample's matches (its failures included), into a row.
CachedPair SolveCorrespondenceSample(const CorrespondenceSample& sample,
                                     const GeometricPoseOptions& options, int64_t index,
                                     int net_width, int net_height);

// Sample `index` of a cache seeded with `seed`: MixHash(MixHash(seed) + index).
uint64_t CorrespondenceSampleSeed(uint64_t seed, int64_t index);

struct CorrespondenceCacheOptions : CacheBuildOptions {
  int64_t count = 1000;              // samples, rows [0, count)
  uint64_t seed = 0;                 // row i is CorrespondenceSampleSeed(seed, i)
  CorrespondenceSceneOptions scene;  // what the samples are drawn from
  GeometricPoseOptions geometric;    // the solver run on each

  CorrespondenceCacheOptions() { rows_per_part = 64; }  // rows take milliseconds
  void Check() const;
};

// A training cache of options.count generated samples (the rows of options' shard), resumable and
// parallel like PrepareCache (data/prepare_cache.h). PrepareReport::image_errors stays 0.
std::optional<PrepareReport> GenerateCorrespondenceCache(const CorrespondenceCacheOptions& options,
                                                         const std::string& out,
                                                         const CacheProgress& progress,
                                                         std::string* error);

}  // namespace uafusion
