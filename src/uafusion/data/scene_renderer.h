// A small ray-caster for seeded synthetic scenes with exact depth and pose: axis-aligned
// textured boxes (a room seen from inside, furniture from outside) with procedural multi-scale
// textures, Lambert shading and supersampling, so SIFT sees real image structure, not aliasing.
//
// World frame: OpenCV-like, y down. A view's pose is cam_from_world (x_cam = R x_world + t).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "uafusion/geometry/camera.h"

namespace uafusion {

struct RenderOptions {
  int supersample = 2;       // samples per pixel side (2: 4 samples a pixel)
  double exposure = 1.0;     // gain on the shaded radiance
  double noise_sigma = 1.5;  // sensor noise, in 8-bit grey levels
  uint64_t noise_seed = 0;   // the sensor noise is a hash of this and the pixel

  void Check() const;
};

struct RenderedView {
  cv::Mat image;  // CV_8UC3, BGR
  cv::Mat depth;  // CV_32F, z in the camera frame of the central ray; 0 where nothing is hit
};

struct TexturedBox {
  Eigen::Vector3d lo, hi;  // opposite corners, world frame
  bool inside = false;     // seen from inside (a room) or outside (an object)
  uint64_t texture_seed = 0;
  double texture_scale = 1.0;  // texture cycles per world unit at the coarsest octave
};

class SceneRenderer {
 public:
  // A room of about 6 x 3 x 6 units with a few boxes on the floor.
  static SceneRenderer Room(uint64_t seed);

  void AddBox(const TexturedBox& box) { boxes_.push_back(box); }
  RenderedView Render(const Eigen::Matrix3d& R_cam_from_world,
                      const Eigen::Vector3d& t_cam_from_world, const Camera& camera, int width,
                      int height, const RenderOptions& options) const;

 private:
  struct Hit {
    double t = 0;
    int box = -1;
    int axis = 0;
    Eigen::Vector3d p, n;
  };
  bool Intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit* hit) const;
  Eigen::Vector3d Shade(const Hit& hit) const;

  std::vector<TexturedBox> boxes_;
  Eigen::Vector3d light_ = Eigen::Vector3d(0.0, -1.0, 0.0);
};

}  // namespace uafusion
