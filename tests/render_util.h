// A rendered pair with ground truth, small enough for unit tests.
#pragma once

#include <Eigen/Geometry>

#include "uafusion/data/scene_presets.h"
#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion::testing {

struct RenderedPair {
  RenderedView view0, view1;
  Camera camera;
  SyntheticViewPair pair;
  RelativePose cam1_from_cam0;  // unit t
  Eigen::Vector3d t_metric;     // t of cam1_from_cam0 in scene units
};

inline RenderedPair RenderPresetPair(ScenePreset preset, CameraMotion motion, uint64_t seed,
                                     int width = 320, int height = 240, double noise = 1.5) {
  RenderedPair p;
  ViewPairOptions vo;
  vo.width = width;
  vo.height = height;
  p.pair = MakeViewPair(preset, motion, seed, vo);
  p.camera = p.pair.camera;
  RenderOptions o;
  o.noise_sigma = noise;
  o.noise_seed = 1;
  o.num_threads = 2;
  p.view0 = p.pair.scene.Render(p.pair.R0, p.pair.t0, p.camera, width, height, o);
  o.noise_seed = 2;
  o.exposure = 1.05;
  p.view1 = p.pair.scene.Render(p.pair.R1, p.pair.t1, p.camera, width, height, o);
  p.cam1_from_cam0.R = p.pair.R1 * p.pair.R0.transpose();
  p.t_metric = p.pair.t1 - p.cam1_from_cam0.R * p.pair.t0;
  p.cam1_from_cam0.t = p.t_metric.normalized();
  return p;
}

inline RenderedPair RenderRoomPair(uint64_t seed, int width = 320, int height = 240,
                                   double noise = 1.5) {
  return RenderPresetPair(ScenePreset::kIndoor, CameraMotion::kGeneral, seed, width, height, noise);
}

}  // namespace uafusion::testing
