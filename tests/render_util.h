// A rendered room pair with ground truth, small enough for unit tests.
#pragma once

#include <Eigen/Geometry>

#include "uafusion/data/scene_renderer.h"
#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion::testing {

struct RenderedPair {
  RenderedView view0, view1;
  Camera camera;
  Eigen::Matrix3d R0, R1;  // cam_from_world
  Eigen::Vector3d t0, t1;
  RelativePose cam1_from_cam0;  // unit t
  Eigen::Vector3d t_metric;     // t of cam1_from_cam0 in scene units
};

inline RenderedPair RenderRoomPair(uint64_t seed, int width = 320, int height = 240,
                                   double noise = 1.5) {
  RenderedPair p;
  const SceneRenderer scene = SceneRenderer::Room(seed);
  p.camera = Camera{0.9 * width, 0.9 * width, 0.5 * (width - 1), 0.5 * (height - 1)};
  p.R0 = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  p.t0 = -p.R0 * Eigen::Vector3d(0.2, 0.0, -2.0);
  p.R1 =
      Eigen::AngleAxisd(0.08, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix() * p.R0;
  p.t1 = -p.R1 * Eigen::Vector3d(0.5, -0.1, -1.9);
  RenderOptions o;
  o.noise_sigma = noise;
  o.noise_seed = 1;
  p.view0 = scene.Render(p.R0, p.t0, p.camera, width, height, o);
  o.noise_seed = 2;
  o.exposure = 1.05;
  p.view1 = scene.Render(p.R1, p.t1, p.camera, width, height, o);
  p.cam1_from_cam0.R = p.R1 * p.R0.transpose();
  p.t_metric = p.t1 - p.cam1_from_cam0.R * p.t0;
  p.cam1_from_cam0.t = p.t_metric.normalized();
  return p;
}

}  // namespace uafusion::testing
