// A small ray-caster for seeded synthetic scenes with exact depth and pose: textured
// axis-aligned boxes (a room seen from inside, objects from outside), spheres and upright capped
// cylinders, with procedural or image textures (bilinear, wrapped) from rich to flat, Lambert
// shading and supersampling, so SIFT sees real image structure, not aliasing. Every pixel is a pure
// function of the scene, the pose and the seeds, so the output is the same whatever the number of
// threads.
//
// World frame: OpenCV-like, y down. A view's pose is cam_from_world (x_cam = R x_world + t).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "uafusion/geometry/camera.h"

namespace uafusion {

struct RenderOptions {
  int supersample = 2;       // samples per pixel side (2: 4 samples a pixel)
  double exposure = 1.0;     // gain on the shaded radiance
  double noise_sigma = 1.5;  // sensor noise, in 8-bit grey levels
  double blur_sigma = 0.0;   // Gaussian blur of the final image, pixels (0: none)
  uint64_t noise_seed = 0;   // the sensor noise is a hash of this and the pixel
  int num_threads = 1;       // rows are split across this many threads

  void Check() const;
};

struct RenderedView {
  cv::Mat image;    // CV_8UC3, BGR
  cv::Mat depth;    // CV_32F, z in the camera frame of the central ray; 0 where nothing is hit
  cv::Mat surface;  // CV_32S, id of the flat face or sphere hit by the central ray; -1 for none
};

enum class TexturePattern { kNoise, kStripes, kGradient, kFlat, kImage };

struct SurfaceTexture {
  TexturePattern pattern = TexturePattern::kNoise;
  uint64_t seed = 0;
  double scale = 1.0;     // cycles per world unit at the coarsest octave
  double richness = 1.0;  // contrast in [0, 1]; 0 is a flat colour
  int image = -1;         // kImage: index into the renderer's image textures
};

struct TexturedBox {
  Eigen::Vector3d lo, hi;  // opposite corners, world frame
  bool inside = false;     // seen from inside (a room) or outside (an object)
  SurfaceTexture texture;
};

struct TexturedSphere {
  Eigen::Vector3d center;
  double radius = 1.0;
  SurfaceTexture texture;
};

// Axis along the world y axis (down), from y0 to y1, closed by two flat caps.
struct TexturedCylinder {
  Eigen::Vector2d center;  // (x, z)
  double radius = 0.5;
  double y0 = -1.0, y1 = 0.0;
  SurfaceTexture texture;
};

class SceneRenderer {
 public:
  void AddBox(const TexturedBox& box) { boxes_.push_back(box); }
  void AddSphere(const TexturedSphere& s) { spheres_.push_back(s); }
  void AddCylinder(const TexturedCylinder& c) { cylinders_.push_back(c); }
  // Image textures as CV_32FC3 linear RGB in [0, 1] (see LoadImageTextures); shared, not copied.
  void SetImageTextures(std::shared_ptr<const std::vector<cv::Mat>> images) {
    images_ = std::move(images);
  }
  void SetLight(const Eigen::Vector3d& position) { light_ = position; }

  RenderedView Render(const Eigen::Matrix3d& R_cam_from_world,
                      const Eigen::Vector3d& t_cam_from_world, const Camera& camera, int width,
                      int height, const RenderOptions& options) const;

  // Surface ids: box b face f (f = 2 * axis + side) is 6 * b + f; sphere s is 6 * boxes + s;
  // cylinder c is 6 * boxes + spheres + 3 * c + k (k = 0 side, 1 cap at y0, 2 cap at y1).
  // Whether a surface id is a flat face, and whether it carries texture.
  bool IsFlat(int surface) const;
  bool IsTextured(int surface) const;

 private:
  struct Hit {
    double t = 0;
    int surface = -1;
    Eigen::Vector3d p, n;
  };
  bool Intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit* hit) const;
  Eigen::Vector3d Shade(const Hit& hit) const;
  const SurfaceTexture& TextureOf(int surface) const;

  std::vector<TexturedBox> boxes_;
  std::vector<TexturedSphere> spheres_;
  std::vector<TexturedCylinder> cylinders_;
  std::shared_ptr<const std::vector<cv::Mat>> images_;
  Eigen::Vector3d light_ = Eigen::Vector3d(0.0, -1.0, 0.0);
};

}  // namespace uafusion
