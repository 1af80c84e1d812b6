#include "uafusion/data/correspondence_generator.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include "uafusion/util/hash.h"
#include "uafusion/util/random.h"

namespace uafusion {

std::string ToString(CorrespondenceMotion motion) {
  return EnumToString(kCorrespondenceMotionNames, motion);
}

namespace {

constexpr double kDegToRad = M_PI / 180.0;

void Require(bool ok, const char* field, const char* what) {
  if (!ok)
    throw std::invalid_argument(std::string("CorrespondenceSceneOptions: ") + field + " " + what);
}

// The ranges as [lo, hi] with 0 <= lo <= hi (and hi <= top when top is given).
void RequireRange(double lo, double hi, const char* field, double top = HUGE_VAL) {
  Require(lo >= 0.0 && lo <= hi && hi <= top, field, "must be an ordered range within its bounds");
}

}  // namespace

void CorrespondenceSceneOptions::Check() const {
  RequireRange(general_scene_probability, 1.0, "general_scene_probability", 1.0);
  RequireRange(planar_scene_probability, 1.0 - general_scene_probability,
               "planar_scene_probability (plus general_scene_probability)", 1.0);
  Require(min_near_depth > 0.0, "min_near_depth", "must be > 0");
  RequireRange(min_near_depth, max_near_depth, "max_near_depth");
  Require(min_depth_ratio >= 1.0, "min_depth_ratio", "must be >= 1");
  RequireRange(min_depth_ratio, max_depth_ratio, "max_depth_ratio");
  RequireRange(0.0, max_clustered_share, "max_clustered_share", 1.0);
  Require(max_clusters >= 1, "max_clusters", "must be >= 1");
  Require(cluster_radius > 0.0, "cluster_radius", "must be > 0");
  double weights = 0.0;
  for (double w : motion_weights) {
    Require(w >= 0.0 && std::isfinite(w), "motion_weights", "must be finite and >= 0");
    weights += w;
  }
  Require(weights > 0.0, "motion_weights", "must not all be 0");
  RequireRange(0.0, max_handheld_rotation_deg, "max_handheld_rotation_deg", 90.0);
  RequireRange(0.0, max_forward_yaw_deg, "max_forward_yaw_deg", 90.0);
  RequireRange(0.0, max_small_rotation_deg, "max_small_rotation_deg", 90.0);
  Require(max_orbit_deg > 0.0 && max_orbit_deg < 180.0, "max_orbit_deg", "must be in (0, 180)");
  Require(min_rotation_baseline > 0.0, "min_rotation_baseline", "must be > 0");
  RequireRange(min_rotation_baseline, max_rotation_baseline, "max_rotation_baseline", 1.0);
  Require(min_fov_deg > 0.0, "min_fov_deg", "must be > 0");
  RequireRange(min_fov_deg, max_fov_deg, "max_fov_deg", 170.0);
  RequireRange(0.0, focal_jitter, "focal_jitter", 0.9);
  RequireRange(0.0, separate_camera_probability, "separate_camera_probability", 1.0);
  RequireRange(0.0, max_aspect_jitter, "max_aspect_jitter", 0.5);
  RequireRange(0.0, max_principal_offset, "max_principal_offset", 0.45);
  Require(!image_sizes.empty(), "image_sizes", "must not be empty");
  for (const auto& [w, h] : image_sizes) Require(w >= 16 && h >= 16, "image_sizes", "under 16 px");
  RequireRange(min_noise_px, max_noise_px, "min_noise_px/max_noise_px", 100.0);
  RequireRange(0.0, noise_spread, "noise_spread", 3.0);
  RequireRange(min_outlier_ratio, max_outlier_ratio, "min_outlier_ratio/max_outlier_ratio", 0.95);
  RequireRange(0.0, max_structured_share, "max_structured_share", 1.0);
  Require(min_repeat_period_px > 0.0, "min_repeat_period_px", "must be > 0");
  RequireRange(min_repeat_period_px, max_repeat_period_px, "max_repeat_period_px");
  Require(max_repeat_group >= 4, "max_repeat_group", "must be >= 4");
  Require(min_matches >= 1, "min_matches", "must be >= 1");
  Require(max_matches >= min_matches, "max_matches", "must be >= min_matches");
  Require(max_redraws >= 1, "max_redraws", "must be >= 1");
}

namespace {

// log-uniform in [lo, hi] for lo > 0, else uniform (a range starting at 0 has no log).
double LogUniform(std::mt19937_64& rng, double lo, double hi) {
  if (lo <= 0.0 || lo == hi) return Uniform(rng, lo, hi);
  return std::exp(Uniform(rng, std::log(lo), std::log(hi)));
}

Eigen::Matrix3d RandomRotation(std::mt19937_64& rng, double max_deg) {
  const double angle = Uniform(rng, 0.0, max_deg) * kDegToRad;
  return Eigen::AngleAxisd(angle, RandomUnitVector(rng)).toRotationMatrix();
}

// The horizontal fov of focal fx on a width w image, degrees, and back.
double FovDeg(double fx, int w) { return 2.0 * std::atan(0.5 * w / fx) / kDegToRad; }
double FocalForFov(double fov_deg, int w) { return 0.5 * w / std::tan(0.5 * fov_deg * kDegToRad); }

// One view's camera and image.
struct View {
  Camera camera;
  int width = 0, height = 0;
  double fov_deg = 0.0;
};

// A camera of focal fx on the image: fy a little off fx, the principal point off centre.
View MakeView(const CorrespondenceSceneOptions& o, std::mt19937_64& rng, int w, int h, double fx) {
  const double a = o.max_aspect_jitter, p = o.max_principal_offset;
  View v{Camera{fx, fx * (1.0 + Uniform(rng, -a, a)), 0.5 * (w - 1) + Uniform(rng, -p, p) * w,
                0.5 * (h - 1) + Uniform(rng, -p, p) * h},
         w, h, FovDeg(fx, w)};
  return v;
}

View DrawView(const CorrespondenceSceneOptions& o, std::mt19937_64& rng) {
  const auto& sizes = o.image_sizes;
  const auto [w, h] = sizes[std::uniform_int_distribution<size_t>(0, sizes.size() - 1)(rng)];
  const double fov = Uniform(rng, o.min_fov_deg, o.max_fov_deg);
  View v = MakeView(o, rng, w, h, FocalForFov(fov, w));
  v.fov_deg = fov;  // exactly the drawn one, not its round trip through the focal length
  return v;
}

// Camera 1: another camera, or camera 0's model with its own zoom, kept in the fov range.
View DrawSecondView(const CorrespondenceSceneOptions& o, std::mt19937_64& rng, const View& v0) {
  if (Uniform(rng, 0.0, 1.0) < o.separate_camera_probability) return DrawView(o, rng);
  const double j = o.focal_jitter;
  const double fov = std::clamp(FovDeg(v0.camera.fx * (1.0 + Uniform(rng, -j, j)), v0.width),
                                o.min_fov_deg, o.max_fov_deg);
  View v = MakeView(o, rng, v0.width, v0.height, FocalForFov(fov, v0.width));
  v.fov_deg = fov;
  return v;
}

// The smallest field of view of both images (vertical on a wide image), degrees: rotations stay
// within half of it so the two views look at the same scene.
double NarrowestFovDeg(const View& a, const View& b) {
  double fov = 180.0;
  for (const View* v : {&a, &b})
    fov = std::min({fov, FovDeg(v->camera.fx, v->width), FovDeg(v->camera.fy, v->height)});
  return fov;
}

// The scene and motion of one try at a geometry that the two views share.
struct Geometry {
  CorrespondenceMotion motion = CorrespondenceMotion::kHandheld;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();     // cam1_from_cam0
  Eigen::Vector3d t = Eigen::Vector3d::Zero();         // metric
  double near = 1.0, far = 2.0;                        // depth range in camera 0
  Eigen::Vector3d plane_n = Eigen::Vector3d::UnitZ();  // dominant plane n . X = plane_d
  double plane_d = 1.0;
  std::vector<Eigen::Vector2d> clusters;  // texture cluster centres in image 0, px
  double cluster_sigma_px = 1.0;
  double clustered_share = 0.0;
};

// camera 1's pose from its centre c1 in camera 0's frame and R = cam1_from_cam0's rotation.
void SetPose(const Eigen::Matrix3d& R, const Eigen::Vector3d& c1, Geometry* g) {
  g->R = R;
  g->t = -R * c1;
}

// Orbit: camera 0 turned rigidly about the scene centre S on its axis (so camera 1 looks at S
// too), by the angle that makes a unit baseline (at most max_orbit_deg), then a small wobble.
void DrawOrbit(const CorrespondenceSceneOptions& o, std::mt19937_64& rng, Geometry* g) {
  const double D = std::sqrt(g->near * g->far);
  const Eigen::Vector3d S(0.0, 0.0, D);
  const double angle =
      std::min(2.0 * std::asin(std::min(1.0, 0.5 / D)), o.max_orbit_deg * kDegToRad);
  const Eigen::Vector3d axis = Eigen::Vector3d(Uniform(rng, -0.3, 0.3), 1.0, 0.0).normalized();
  const double sign = Uniform(rng, 0.0, 1.0) < 0.5 ? -1.0 : 1.0;
  const Eigen::Matrix3d cam0_from_cam1 = Eigen::AngleAxisd(sign * angle, axis).toRotationMatrix() *
                                         RandomRotation(rng, o.max_small_rotation_deg);
  const Eigen::Vector3d c1 = S - Eigen::AngleAxisd(sign * angle, axis) * S;
  SetPose(cam0_from_cam1.transpose(), c1, g);
}

void DrawMotion(const CorrespondenceSceneOptions& o, std::mt19937_64& rng, double narrow_fov,
                Geometry* g) {
  std::discrete_distribution<int> pick(o.motion_weights.begin(), o.motion_weights.end());
  g->motion = static_cast<CorrespondenceMotion>(pick(rng));
  const double max_turn = std::min(o.max_handheld_rotation_deg, 0.5 * narrow_fov);
  const double small = o.max_small_rotation_deg;
  switch (g->motion) {
    case CorrespondenceMotion::kHandheld: {
      const Eigen::Vector3d c1 = RandomUnitVector(rng);  // before R: see util/random.h
      SetPose(RandomRotation(rng, max_turn), c1, g);
      break;
    }
    case CorrespondenceMotion::kForward: {
      const Eigen::Matrix3d R = RotationFromEuler(EulerAngles{
          Uniform(rng, -o.max_forward_yaw_deg, o.max_forward_yaw_deg) * kDegToRad,
          Uniform(rng, -small, small) * kDegToRad, Uniform(rng, -small, small) * kDegToRad});
      SetPose(R, (Eigen::Vector3d::UnitZ() + 0.1 * RandomUnitVector(rng)).normalized(), g);
      break;
    }
    case CorrespondenceMotion::kOrbit:
      DrawOrbit(o, rng, g);
      break;
    case CorrespondenceMotion::kSideways: {
      const double side = Uniform(rng, 0.0, 1.0) < 0.5 ? -1.0 : 1.0;
      const Eigen::Vector3d c1 = side * Eigen::Vector3d::UnitX() + 0.1 * RandomUnitVector(rng);
      SetPose(RandomRotation(rng, small), c1.normalized(), g);
      break;
    }
    case CorrespondenceMotion::kRotation: {
      const double b = LogUniform(rng, o.min_rotation_baseline, o.max_rotation_baseline);
      const Eigen::Vector3d c1 = b * g->near * RandomUnitVector(rng);  // before R, as above
      SetPose(RandomRotation(rng, max_turn), c1, g);
      break;
    }
  }
}

// Depth range, dominant plane (facing camera 0, tilted, inside the depth range) and texture
// clusters of one try.
void DrawScene(const CorrespondenceSceneOptions& o, std::mt19937_64& rng, const View& v0,
               Geometry* g) {
  g->near = LogUniform(rng, o.min_near_depth, o.max_near_depth);
  g->far = g->near * LogUniform(rng, o.min_depth_ratio, o.max_depth_ratio);
  g->plane_n = (Eigen::Vector3d::UnitZ() + 0.7 * RandomUnitVector(rng)).normalized();
  if (g->plane_n.z() < 0.3) g->plane_n = (g->plane_n + Eigen::Vector3d::UnitZ()).normalized();
  g->plane_d = g->plane_n.z() * g->near * std::pow(g->far / g->near, Uniform(rng, 0.2, 0.8));
  g->clusters.clear();
  const int k = std::uniform_int_distribution<int>(1, o.max_clusters)(rng);
  for (int i = 0; i < k; ++i) {
    const double y = Uniform(rng, 0, v0.height - 1);  // y before x: see util/random.h
    g->clusters.emplace_back(Uniform(rng, 0, v0.width - 1), y);
  }
  g->cluster_sigma_px = o.cluster_radius * std::hypot(v0.width, v0.height);
  g->clustered_share = Uniform(rng, 0.0, o.max_clustered_share);
}

bool InImage(const Eigen::Vector2d& px, const View& v) {
  return px.x() >= 0.0 && px.y() >= 0.0 && px.x() <= v.width - 1 && px.y() <= v.height - 1;
}

// A keypoint in image 0: near a texture cluster (clustered_share of them), else anywhere.
Eigen::Vector2d DrawKeypoint(const Geometry& g, const View& v0, std::mt19937_64& rng) {
  if (Uniform(rng, 0.0, 1.0) < g.clustered_share) {
    std::normal_distribution<double> spread(0.0, g.cluster_sigma_px);
    const Eigen::Vector2d c =
        g.clusters[std::uniform_int_distribution<size_t>(0, g.clusters.size() - 1)(rng)];
    for (int tries = 0; tries < 4; ++tries) {
      const Eigen::Vector2d px = c + DrawLastFirst<2>([&] { return spread(rng); });
      if (InImage(px, v0)) return px;
    }
  }
  return {Uniform(rng, 0, v0.width - 1), Uniform(rng, 0, v0.height - 1)};
}

Eigen::Vector3d Ray(const View& v, const Eigen::Vector2d& px) {
  return v.camera.Normalize(px).homogeneous();
}

// The depth along camera 0's ray through px: on the plane (planar), else log-uniform in the
// range; nullopt where the plane is behind, grazing or far outside the depth range.
std::optional<double> DrawDepth(const Geometry& g, const Eigen::Vector3d& ray, bool planar,
                                std::mt19937_64& rng) {
  if (!planar) return LogUniform(rng, g.near, g.far);
  const double denom = g.plane_n.dot(ray);
  if (denom < 0.05) return std::nullopt;
  const double z = g.plane_d / denom;
  if (z < 0.5 * g.near || z > 2.0 * g.far) return std::nullopt;
  return z;
}

// X's pixel in image 1 when X is in front of camera 1 and inside image 1.
std::optional<Eigen::Vector2d> SeenInView1(const Geometry& g, const View& v1,
                                           const Eigen::Vector3d& X) {
  const Eigen::Vector3d Y = g.R * X + g.t;
  if (Y.z() < 1e-3 * g.near) return std::nullopt;
  const Eigen::Vector2d px = v1.camera.Project(Y);
  if (!InImage(px, v1)) return std::nullopt;
  return px;
}

// One correspondence before noise.
struct Match {
  Eigen::Vector2d x0, x1;
  Eigen::Vector3d X = Eigen::Vector3d::Zero();  // the true point of an inlier
  bool inlier = false;
  bool noisy = false;  // noise is added (inliers and repeated-texture outliers)
};

// Up to n inliers of the geometry, drawn by rejection within a budget of tries.
std::vector<Match> DrawInliers(const Geometry& g, const View& v0, const View& v1,
                               double planar_share, int n, std::mt19937_64& rng) {
  std::vector<Match> out;
  for (int tries = 0; static_cast<int>(out.size()) < n && tries < 30 * n + 300; ++tries) {
    const Eigen::Vector2d px0 = DrawKeypoint(g, v0, rng);
    const Eigen::Vector3d ray = Ray(v0, px0);
    const auto z = DrawDepth(g, ray, Uniform(rng, 0.0, 1.0) < planar_share, rng);
    if (!z) continue;
    const Eigen::Vector3d X = *z * ray;
    const auto px1 = SeenInView1(g, v1, X);
    if (px1) out.push_back({px0, *px1, X, true, true});
  }
  return out;
}

// Repeated texture: groups of keypoints each matched to the image-1 projection of the scene
// point one fixed 2D period away in image 0 (the next copy of the pattern), a consistent wrong
// offset per group. Fewer than n where the copies leave the images.
std::vector<Match> DrawRepeatedTexture(const CorrespondenceSceneOptions& o, const Geometry& g,
                                       const View& v0, const View& v1, double planar_share, int n,
                                       std::mt19937_64& rng) {
  std::vector<Match> out;
  for (int tries = 0; static_cast<int>(out.size()) < n && tries < 30 * n + 300;) {
    const double angle = Uniform(rng, -M_PI, M_PI);
    const Eigen::Vector2d period = Uniform(rng, o.min_repeat_period_px, o.max_repeat_period_px) *
                                   Eigen::Vector2d(std::cos(angle), std::sin(angle));
    const int group = std::uniform_int_distribution<int>(4, o.max_repeat_group)(rng);
    for (int k = 0; k < group && static_cast<int>(out.size()) < n; ++k, ++tries) {
      const Eigen::Vector2d px0 = DrawKeypoint(g, v0, rng);
      const auto z = DrawDepth(g, Ray(v0, px0), Uniform(rng, 0.0, 1.0) < planar_share, rng);
      if (!z || !SeenInView1(g, v1, *z * Ray(v0, px0)) || !InImage(px0 + period, v0)) continue;
      const auto copy = SeenInView1(g, v1, *z * Ray(v0, px0 + period));
      if (copy) out.push_back({px0, *copy, Eigen::Vector3d::Zero(), false, true});
    }
  }
  return out;
}

// Uniform random outliers: a real keypoint in image 0, anything in image 1.
void AddRandomOutliers(const Geometry& g, const View& v0, const View& v1, size_t total,
                       std::mt19937_64& rng, std::vector<Match>* matches) {
  while (matches->size() < total) {
    const double y1 = Uniform(rng, 0, v1.height - 1);  // y before x: see util/random.h
    const Eigen::Vector2d x1(Uniform(rng, 0, v1.width - 1), y1);
    matches->push_back({DrawKeypoint(g, v0, rng), x1, Eigen::Vector3d::Zero(), false, false});
  }
}

// What a sample draws once, before any geometry: the per-sample levels.
struct Levels {
  int num_matches = 0;
  double outlier_ratio = 0.0, structured_share = 0.0, noise_px = 0.0, planar_share = 0.0;
};

Levels DrawLevels(const CorrespondenceSceneOptions& o, std::mt19937_64& rng) {
  Levels l;
  l.num_matches =
      std::clamp(static_cast<int>(std::lround(LogUniform(rng, o.min_matches, o.max_matches))),
                 o.min_matches, o.max_matches);
  l.outlier_ratio = Uniform(rng, o.min_outlier_ratio, o.max_outlier_ratio);
  l.structured_share = Uniform(rng, 0.0, o.max_structured_share);
  l.noise_px = LogUniform(rng, o.min_noise_px, o.max_noise_px);
  const double u = Uniform(rng, 0.0, 1.0);
  l.planar_share = u < o.general_scene_probability ? 0.0
                   : u < o.general_scene_probability + o.planar_scene_probability
                       ? 1.0
                       : Uniform(rng, 0.0, 1.0);
  return l;
}

// The geometry whose inliers are all seen, or after max_redraws tries the one with the most.
Geometry DrawOverlappingGeometry(const CorrespondenceSceneOptions& o, const View& v0,
                                 const View& v1, const Levels& l, int n_in, std::mt19937_64& rng,
                                 std::vector<Match>* inliers, int* draws) {
  Geometry best;
  inliers->clear();
  for (int k = 0; k < o.max_redraws; ++k) {
    *draws = k + 1;
    Geometry g;
    DrawScene(o, rng, v0, &g);
    DrawMotion(o, rng, NarrowestFovDeg(v0, v1), &g);
    std::vector<Match> in = DrawInliers(g, v0, v1, l.planar_share, n_in, rng);
    if (k == 0 || in.size() > inliers->size()) {
      best = g;
      *inliers = std::move(in);
    }
    if (static_cast<int>(inliers->size()) >= n_in) break;
  }
  return best;
}

// Noise on the noisy matches (a per-point sigma around the sample's level), then the matches
// shuffled into the sample.
void Finish(std::vector<Match> m, double noise_px, double spread, std::mt19937_64& rng,
            CorrespondenceSample* s) {
  std::shuffle(m.begin(), m.end(), rng);
  std::normal_distribution<double> g(0.0, 1.0);
  for (const Match& x : m) {
    const double sigma =
        x.noisy ? noise_px * std::clamp(std::exp(spread * g(rng)), 1.0 / 3.0, 3.0) : 0.0;
    const Eigen::Vector2d e0 = DrawLastFirst<2>([&] { return g(rng); });
    const Eigen::Vector2d e1 = DrawLastFirst<2>([&] { return g(rng); });
    s->matches.Add(x.x0 + sigma * e0, x.x1 + sigma * e1, 1.0);
    s->is_inlier.push_back(x.inlier);
    s->point_noise_px.push_back(sigma);
    s->points.push_back(x.X);
  }
}

}  // namespace

CorrespondenceSample DrawCorrespondenceSample(const CorrespondenceSceneOptions& o, uint64_t seed) {
  o.Check();
  std::mt19937_64 rng(seed);
  CorrespondenceSample s;
  s.seed = seed;
  const Levels l = DrawLevels(o, rng);
  const View v0 = DrawView(o, rng), v1 = DrawSecondView(o, rng, v0);
  // Rounded inside [min, max] outlier ratio (max first), so the share as made stays in range.
  const double N = l.num_matches;
  const int most_out = static_cast<int>(std::floor(o.max_outlier_ratio * N + 1e-9));
  const int least_out =
      std::min(most_out, static_cast<int>(std::ceil(o.min_outlier_ratio * N - 1e-9)));
  const int n_out_drawn =
      std::clamp(static_cast<int>(std::lround(l.outlier_ratio * N)), least_out, most_out);
  std::vector<Match> m;
  const Geometry g = DrawOverlappingGeometry(o, v0, v1, l, l.num_matches - n_out_drawn, rng, &m,
                                             &s.geometry_draws);
  // Fewer inliers than drawn: the outliers shrink with them, to at most the drawn ratio.
  const int n_in = static_cast<int>(m.size());
  const int n_out =
      n_in == l.num_matches - n_out_drawn
          ? n_out_drawn
          : static_cast<int>(std::floor(n_in * l.outlier_ratio / (1.0 - l.outlier_ratio)));
  const int n_repeated = static_cast<int>(std::lround(l.structured_share * n_out));
  for (Match& r : DrawRepeatedTexture(o, g, v0, v1, l.planar_share, n_repeated, rng))
    m.push_back(r);
  AddRandomOutliers(g, v0, v1, n_in + n_out, rng, &m);
  Finish(std::move(m), l.noise_px, o.noise_spread, rng, &s);

  s.motion = g.motion;
  s.fov0_deg = v0.fov_deg;
  s.fov1_deg = v1.fov_deg;
  s.planar_share = l.planar_share;
  s.noise_px = l.noise_px;
  s.num_matches = static_cast<int>(s.matches.size());
  s.drawn_matches = l.num_matches;
  s.outlier_ratio = s.num_matches > 0 ? double(n_out) / s.num_matches : 0.0;
  s.near_depth = g.near;
  s.far_depth = g.far;
  s.camera0 = v0.camera;
  s.camera1 = v1.camera;
  s.width0 = v0.width;
  s.height0 = v0.height;
  s.width1 = v1.width;
  s.height1 = v1.height;
  s.t_metric = g.t;
  s.cam1_from_cam0.R = g.R;
  s.cam1_from_cam0.t = g.t.normalized();
  return s;
}

std::string CorrespondenceSampleQuery(const CorrespondenceSample& s) {
  return fmt::format(
      "motion={}&fov={:.1f}&fov1={:.1f}&planar={:.2f}&noise={:.2f}&outliers={:.2f}&n={}",
      ToString(s.motion), s.fov0_deg, s.fov1_deg, s.planar_share, s.noise_px, s.outlier_ratio,
      s.num_matches);
}

CachedPair CachedPairFromSample(const CorrespondenceSample& s, const GeometricPoseResult& solved,
                                int64_t index, int net_width, int net_height) {
  CachedPair p;
  // Blank images: the network's image branch learns nothing from these rows, only its point
  // branch; mid grey is what a normalized zero image looks like.
  p.net_image0 = cv::Mat(net_height, net_width, CV_8UC3, cv::Scalar::all(128));
  p.net_image1 = cv::Mat(net_height, net_width, CV_8UC3, cv::Scalar::all(128));
  const cv::Size net(net_width, net_height);
  p.net_camera0 = NetworkCamera(s.camera0, cv::Size(s.width0, s.height0), net);
  p.net_camera1 = NetworkCamera(s.camera1, cv::Size(s.width1, s.height1), net);
  SetCachedSolution(solved, s.matches, s.camera0, s.camera1, &p);
  SetCachedGroundTruth(s.cam1_from_cam0, s.t_metric, &p);
  p.index = index;
  p.image0 = fmt::format("corr/{}/0", s.seed);
  p.image1 = fmt::format("corr/{}/1?{}", s.seed, CorrespondenceSampleQuery(s));
  return p;
}

CachedPair SolveCorrespondenceSample(const CorrespondenceSample& s,
                                     const GeometricPoseOptions& options, int64_t index,
                                     int net_width, int net_height) {
  const GeometricPoseResult solved =
      EstimateGeometricPose(s.matches, s.camera0, s.camera1, options);
  return CachedPairFromSample(s, solved, index, net_width, net_height);
}

uint64_t CorrespondenceSampleSeed(uint64_t seed, int64_t index) {
  return MixHash(MixHash(seed) + static_cast<uint64_t>(index));
}

void CorrespondenceCacheOptions::Check() const {
  CacheBuildOptions::Check();
  if (count < 0) throw std::invalid_argument("CorrespondenceCacheOptions: count < 0");
  scene.Check();
  geometric.Check();
}

std::optional<PrepareReport> GenerateCorrespondenceCache(const CorrespondenceCacheOptions& o,
                                                         const std::string& out,
                                                         const CacheProgress& progress,
                                                         std::string* error) {
  o.Check();
  CacheBuildOptions build = o;
  if (build.source.empty()) build.source = fmt::format("gencorr:seed={}", o.seed);
  const auto produce = [&o](int64_t index, std::string*) -> std::optional<CachedPair> {
    const CorrespondenceSample s =
        DrawCorrespondenceSample(o.scene, CorrespondenceSampleSeed(o.seed, index));
    return SolveCorrespondenceSample(s, o.geometric, index, o.width, o.height);
  };
  return BuildCacheResumably(o.count, produce, out, build, progress, error);
}

}  // namespace uafusion
