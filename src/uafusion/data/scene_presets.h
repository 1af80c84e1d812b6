// Seeded scene presets and camera motions for `uafusion synth`, resembling the paper's datasets
// and its hard cases (Sec. 4.3):
//   indoor  a room with furniture boxes, handheld motion (SUN3D / RGB-D / ScanNet-like)
//   object  a cluster of boxes, spheres and cylinders on a ground plane, orbited with a larger
//   baseline (MVS-like) shapes  random textured boxes, spheres and cylinders floating in front of a
//   far backdrop (Scenes11-like) planar  one dominant textured plane (the homography degeneracy)
// Motions, relative to camera 0: general, forward (along the optical axis), sideways (along x),
// rotation (a baseline 50x shorter: near pure rotation).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "uafusion/data/scene_renderer.h"
#include "uafusion/util/enum_strings.h"

namespace uafusion {

enum class ScenePreset { kIndoor, kObject, kShapes, kPlanar };
enum class CameraMotion { kGeneral, kForward, kSideways, kRotation };
inline constexpr EnumTable<ScenePreset, 4> kScenePresetNames = {{{ScenePreset::kIndoor, "indoor"},
                                                                 {ScenePreset::kObject, "object"},
                                                                 {ScenePreset::kShapes, "shapes"},
                                                                 {ScenePreset::kPlanar, "planar"}}};
inline constexpr EnumTable<CameraMotion, 4> kCameraMotionNames = {
    {{CameraMotion::kGeneral, "general"},
     {CameraMotion::kForward, "forward"},
     {CameraMotion::kSideways, "sideways"},
     {CameraMotion::kRotation, "rotation"}}};
std::optional<ScenePreset> ScenePresetFromString(const std::string& s);
std::optional<CameraMotion> CameraMotionFromString(const std::string& s);
std::string ToString(ScenePreset p);
std::string ToString(CameraMotion m);

struct ViewPairOptions {
  int width = 640;                // image width, pixels
  int height = 480;               // image height, pixels
  double fov_deg = 60.0;          // horizontal field of view
  double baseline = 0.0;          // camera baseline, scene units (0: the preset's default)
  double max_rotation_deg = 0.0;  // largest relative rotation (0: the preset's default)
  int num_image_textures = 0;     // user images the scene may use (SceneRenderer::SetImageTextures)
  double image_texture_share = 0.5;  // share of surfaces given a user image, when there are any

  void Check() const;
};

struct SyntheticViewPair {
  SceneRenderer scene;
  Camera camera;           // both views
  Eigen::Matrix3d R0, R1;  // cam_from_world
  Eigen::Vector3d t0, t1;
  ScenePreset preset = ScenePreset::kIndoor;
  CameraMotion motion = CameraMotion::kGeneral;
  double baseline = 0.0;      // |c1 - c0|
  double rotation_deg = 0.0;  // angle of R1 R0^T
};

SyntheticViewPair MakeViewPair(ScenePreset preset, CameraMotion motion, uint64_t seed,
                               const ViewPairOptions& options);

}  // namespace uafusion
