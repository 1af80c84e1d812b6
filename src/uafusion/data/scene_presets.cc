#include "uafusion/data/scene_presets.h"

#include <Eigen/Geometry>
#include <random>
#include <stdexcept>

#include "uafusion/data/procedural_texture.h"
#include "uafusion/util/random.h"

namespace uafusion {

std::optional<ScenePreset> ScenePresetFromString(const std::string& s) {
  return EnumFromString(kScenePresetNames, s);
}

std::optional<CameraMotion> CameraMotionFromString(const std::string& s) {
  return EnumFromString(kCameraMotionNames, s);
}

std::string ToString(ScenePreset p) { return EnumToString(kScenePresetNames, p); }

std::string ToString(CameraMotion m) { return EnumToString(kCameraMotionNames, m); }

void ViewPairOptions::Check() const {
  if (width < 32 || height < 32)
    throw std::invalid_argument("ViewPairOptions: image smaller than 32 px");
  if (!(fov_deg > 1.0 && fov_deg < 170.0))
    throw std::invalid_argument("ViewPairOptions: fov_deg in (1, 170)");
  if (!(baseline >= 0.0) || !(max_rotation_deg >= 0.0))
    throw std::invalid_argument("ViewPairOptions: baseline and max_rotation_deg must be >= 0");
  if (num_image_textures < 0 || !(image_texture_share >= 0.0 && image_texture_share <= 1.0))
    throw std::invalid_argument(
        "ViewPairOptions: num_image_textures >= 0 and image_texture_share in [0, 1]");
}

namespace {

using Rng = std::mt19937_64;

// Mostly rich noise; some stripes, gradients and flat colours, so low-texture views occur. With
// user images, a share of the surfaces takes one of them instead.
struct TextureSource {
  Rng& rng;
  int num_images = 0;
  double image_share = 0.0;
};

SurfaceTexture RandomTexture(TextureSource& src, double scale_lo, double scale_hi) {
  Rng& rng = src.rng;
  SurfaceTexture t;
  if (src.num_images > 0 && Uniform(rng, 0, 1) < src.image_share) {
    t.pattern = TexturePattern::kImage;
    t.image = static_cast<int>(rng() % src.num_images);
    t.scale = Uniform(rng, scale_lo, scale_hi) / 6.0;  // tiles per unit: a tile spans many features
    t.richness = 1.0;
    return t;
  }
  const double p = Uniform(rng, 0, 1);
  t.pattern = p < 0.65  ? TexturePattern::kNoise
              : p < 0.8 ? TexturePattern::kStripes
              : p < 0.9 ? TexturePattern::kGradient
                        : TexturePattern::kFlat;
  t.seed = rng();
  t.scale = Uniform(rng, scale_lo, scale_hi);
  t.richness = t.pattern == TexturePattern::kFlat ? 0.0 : Uniform(rng, 0.5, 1.0);
  return t;
}

void AddRoom(SceneRenderer* s, TextureSource& ts) {
  Rng& rng = ts.rng;
  s->AddBox({{-3, -1.5, -3}, {3, 1.5, 3}, true, RandomTexture(ts, 3, 6)});
  for (int b = 0; b < 4; ++b) {
    const double cx = Uniform(rng, -2, 2), cz = Uniform(rng, -0.5, 2), sx = Uniform(rng, 0.3, 0.8),
                 sz = Uniform(rng, 0.3, 0.8);
    const double sy = Uniform(rng, 0.4, 1.4);
    s->AddBox(
        {{cx - sx, 1.5 - sy, cz - sz}, {cx + sx, 1.5, cz + sz}, false, RandomTexture(ts, 2, 6)});
  }
  s->SetLight({Uniform(rng, -0.5, 0.5), -1.2, Uniform(rng, -0.5, 0.5)});
}

void AddObjectCluster(SceneRenderer* s, TextureSource& ts) {
  Rng& rng = ts.rng;
  s->AddBox({{-15, -15, -15}, {15, 15, 15}, true, RandomTexture(ts, 3, 6)});  // backdrop
  s->AddBox({{-8, 0, -8}, {8, 0.2, 8}, false, RandomTexture(ts, 8, 14)});  // ground, top at y = 0
  const int n = 3 + static_cast<int>(rng() % 3);
  for (int k = 0; k < n; ++k) {
    const double x = Uniform(rng, -0.8, 0.8), z = Uniform(rng, -0.8, 0.8);
    const uint64_t kind = rng() % 3;
    if (kind == 0) {
      const double r = Uniform(rng, 0.25, 0.55);
      s->AddSphere({{x, -r, z}, r, RandomTexture(ts, 10, 20)});
    } else if (kind == 1) {
      const double r = Uniform(rng, 0.15, 0.4), h = Uniform(rng, 0.4, 1.1);
      s->AddCylinder({{x, z}, r, -h, 0.0, RandomTexture(ts, 10, 20)});
    } else {
      const double w = Uniform(rng, 0.2, 0.5), h = Uniform(rng, 0.4, 1.0);
      s->AddBox({{x - w, -h, z - w}, {x + w, 0, z + w}, false, RandomTexture(ts, 10, 20)});
    }
  }
  s->SetLight({1.0, -4.0, -1.0});
}

void AddFloatingShapes(SceneRenderer* s, TextureSource& ts) {
  Rng& rng = ts.rng;
  s->AddBox({{-20, -20, -20}, {20, 20, 20}, true, RandomTexture(ts, 2, 4)});
  const int n = 6 + static_cast<int>(rng() % 5);
  for (int k = 0; k < n; ++k) {
    const double cz = Uniform(rng, 2.5, 9), cy = Uniform(rng, -1.8, 1.8);  // see util/random.h
    const Eigen::Vector3d c(Uniform(rng, -2.5, 2.5), cy, cz);
    const uint64_t kind = rng() % 3;
    if (kind == 0) {
      s->AddSphere({c, Uniform(rng, 0.3, 1.0), RandomTexture(ts, 3, 8)});
    } else if (kind == 1) {
      const double r = Uniform(rng, 0.2, 0.7), h = Uniform(rng, 0.3, 1.0);
      s->AddCylinder({{c.x(), c.z()}, r, c.y() - h, c.y() + h, RandomTexture(ts, 3, 8)});
    } else {
      const Eigen::Vector3d h = DrawLastFirst<3>([&] { return Uniform(rng, 0.2, 0.9); });
      s->AddBox({c - h, c + h, false, RandomTexture(ts, 3, 8)});
    }
  }
  s->SetLight({0.0, -3.0, 0.0});
}

void AddPlane(SceneRenderer* s, TextureSource& ts, double depth) {
  SurfaceTexture t = RandomTexture(ts, 1.5, 4);
  if (t.pattern == TexturePattern::kFlat || t.pattern == TexturePattern::kGradient)
    t.pattern = TexturePattern::kNoise;
  t.richness = std::max(t.richness, 0.6);
  s->AddBox({{-30, -30, depth}, {30, 30, depth + 0.5}, false, t});
  s->SetLight({0.0, -1.0, 0.5 * depth});
}

// A rotation about a random axis by the angle `draw_angle()` gives, the axis drawn first (see
// util/random.h).
template <class DrawAngle>
Eigen::Matrix3d AxisFirstRotation(Rng& rng, DrawAngle&& draw_angle) {
  const Eigen::Vector3d axis = RandomUnitVector(rng);
  return Eigen::AngleAxisd(draw_angle(), axis).toRotationMatrix();
}

// The orientation of a camera at c looking at the object cluster's centre, y down.
Eigen::Matrix3d LookingAtCluster(const Eigen::Vector3d& c) {
  const Eigen::Vector3d z = (Eigen::Vector3d(0, -0.3, 0) - c).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
  Eigen::Matrix3d w;
  w.col(0) = x;
  w.col(1) = z.cross(x);
  w.col(2) = z;
  return w;
}

// Builds the preset's scene and places camera 0 in it (centre c0, orientation world_from_cam0);
// fills in the preset's default baseline and largest rotation where the options leave them 0.
void PlaceScene(ScenePreset preset, TextureSource& ts, SceneRenderer* scene, Eigen::Vector3d* c0,
                Eigen::Matrix3d* world_from_cam0, double* baseline, double* max_rot) {
  Rng& rng = ts.rng;
  switch (preset) {
    case ScenePreset::kIndoor:
      AddRoom(scene, ts);
      *c0 = {Uniform(rng, -1.2, 1.2), Uniform(rng, -0.3, 0.3), Uniform(rng, -2.4, -1.6)};
      {
        const double pitch = Uniform(rng, -0.15, 0.15), yaw = Uniform(rng, -0.4, 0.4);
        *world_from_cam0 = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()))
                               .toRotationMatrix();
      }
      if (*baseline == 0) *baseline = Uniform(rng, 0.1, 0.4);
      if (*max_rot == 0) *max_rot = 10;
      break;
    case ScenePreset::kObject: {
      AddObjectCluster(scene, ts);
      // On a ring around the cluster, looking at its centre.
      const double az = Uniform(rng, -M_PI, M_PI), el = Uniform(rng, 0.25, 0.55),
                   r = Uniform(rng, 2.0, 2.8);
      *c0 = Eigen::Vector3d(r * std::cos(el) * std::sin(az), -r * std::sin(el),
                            -r * std::cos(el) * std::cos(az));
      *world_from_cam0 = LookingAtCluster(*c0);
      if (*baseline == 0)
        *baseline = r * Uniform(rng, 0.15, 0.35);  // an orbit step of 9 to 20 degrees
      if (*max_rot == 0) *max_rot = 20;
      break;
    }
    case ScenePreset::kShapes:
      AddFloatingShapes(scene, ts);
      *c0 = Eigen::Vector3d::Zero();
      *world_from_cam0 = AxisFirstRotation(rng, [&] { return Uniform(rng, -0.1, 0.1); });
      if (*baseline == 0) *baseline = Uniform(rng, 0.3, 0.8);
      if (*max_rot == 0) *max_rot = 15;
      break;
    case ScenePreset::kPlanar:
      AddPlane(scene, ts, Uniform(rng, 3, 6));
      *c0 = Eigen::Vector3d::Zero();
      *world_from_cam0 = AxisFirstRotation(rng, [&] { return Uniform(rng, 0.0, 0.35); });
      if (*baseline == 0) *baseline = Uniform(rng, 0.3, 0.8);
      if (*max_rot == 0) *max_rot = 10;
      break;
  }
}

// The direction of camera 1's centre in camera 0's frame; near pure rotation shortens the baseline
// 50x and widens the rotation 1.5x.
Eigen::Vector3d MotionDirection(CameraMotion motion, Rng& rng, double* baseline,
                                double* rot_scale) {
  switch (motion) {
    case CameraMotion::kGeneral:
      return RandomUnitVector(rng);
    case CameraMotion::kForward:
      return (Eigen::Vector3d::UnitZ() + 0.1 * RandomUnitVector(rng)).normalized();
    case CameraMotion::kSideways: {
      const Eigen::Vector3d wobble = 0.1 * RandomUnitVector(rng);  // first: see util/random.h
      return ((rng() % 2 ? 1.0 : -1.0) * Eigen::Vector3d::UnitX() + wobble).normalized();
    }
    case CameraMotion::kRotation:
      *baseline /= 50.0;
      *rot_scale = 1.5;
      return RandomUnitVector(rng);
  }
  return Eigen::Vector3d::UnitZ();
}

}  // namespace

SyntheticViewPair MakeViewPair(ScenePreset preset, CameraMotion motion, uint64_t seed,
                               const ViewPairOptions& o) {
  o.Check();
  Rng rng(MixHash(seed));
  TextureSource ts{rng, o.num_image_textures, o.image_texture_share};
  SyntheticViewPair p;
  p.preset = preset;
  p.motion = motion;
  const double f = 0.5 * o.width / std::tan(0.5 * o.fov_deg * M_PI / 180.0);
  p.camera = Camera{f, f, 0.5 * (o.width - 1), 0.5 * (o.height - 1)};

  Eigen::Vector3d c0;
  Eigen::Matrix3d world_from_cam0;
  double baseline = o.baseline, max_rot = o.max_rotation_deg, rot_scale = 1.0;
  PlaceScene(preset, ts, &p.scene, &c0, &world_from_cam0, &baseline, &max_rot);
  Eigen::Vector3d dir = MotionDirection(motion, rng, &baseline, &rot_scale);  // camera 0's frame
  const bool orbit = preset == ScenePreset::kObject && motion == CameraMotion::kGeneral;
  if (orbit) {
    // Orbit: move along the ring and turn back towards the centre.
    const double side = rng() % 2 ? 1.0 : -1.0;  // before z: see util/random.h
    dir = Eigen::Vector3d(1, 0, 0.15 * Uniform(rng, -1, 1)).normalized() * side;
  }
  const Eigen::Vector3d c1 = c0 + baseline * (world_from_cam0 * dir);
  Eigen::Matrix3d rel =
      AxisFirstRotation(rng, [&] { return Uniform(rng, 0, rot_scale * max_rot) * M_PI / 180.0; });
  if (orbit) rel = world_from_cam0.transpose() * LookingAtCluster(c1);  // look back at it
  const Eigen::Matrix3d world_from_cam1 = world_from_cam0 * rel;
  p.R0 = world_from_cam0.transpose();
  p.R1 = world_from_cam1.transpose();
  p.t0 = -p.R0 * c0;
  p.t1 = -p.R1 * c1;
  p.baseline = (c1 - c0).norm();
  p.rotation_deg =
      Eigen::AngleAxisd(Eigen::Matrix3d(p.R1 * p.R0.transpose())).angle() * 180.0 / M_PI;
  return p;
}

}  // namespace uafusion
