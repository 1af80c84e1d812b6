// What the network and the fusion read of one pair: both images at the network's resolution, the
// K-normalized correspondences with the solver's inlier flags, and the geometric pose with its
// inverse variances. Inference builds it from a solved pair (MakeNetworkInput); each training-cache
// row holds one (data/training_cache.h), so training and inference batch the same thing
// (train/cache_batch.h).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "uafusion/features/correspondences.h"
#include "uafusion/geometry/camera.h"
#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/pipeline/geometric_pose.h"
#include "uafusion/pipeline/image_pair_solver.h"

namespace uafusion {

struct NetworkInput {
  cv::Mat net_image0, net_image1;           // CV_8UC3 RGB, the network's width x height
  Camera net_camera0, net_camera1;          // their intrinsics (the network does not read them)
  std::vector<Eigen::Vector4f> normalized;  // x0 y0 x1 y1, K-normalized (K^-1 x); a row a match
  std::vector<uint8_t> inlier;              // the solver's final inlier flag, one a match
  GeometricStatus status = GeometricStatus::kSuccess;
  PoseVector theta_g = PoseVector::Zero();   // geometric (alpha, beta, yaw, pitch, roll), radians
  PoseVector lambda_g = PoseVector::Zero();  // its first-order inverse variances, 1/rad^2, what
                                             // the network is trained and fuses with; 0 where it
                                             // failed
  PoseVector sigma_scale = PoseVector::Ones();  // the sigma correction's factor on sigma_g: the
                                                // reported lambda_g is lambda_g / sigma_scale^2
  std::vector<WeightedMinimum> minima;  // geometry's likely minima (the planar twin), theta_g's
                                        // first; empty with one (GeometricPoseResult::minima)

  bool geometry_ok() const { return status == GeometricStatus::kSuccess; }
};

// solved: SolveImagePair on image0/image1, the images as read (before the rot0/rot1 quarter
// turns), whose intrinsics are camera0/camera1. The network images get the same turns but are
// resized to network_size from the images as read, not from the solver's max_side copies.
// Where geometry failed, theta_g and lambda_g stay 0: the network takes over there.
// It is SetNetworkImages, then SetNetworkGeometry(solved.geometric, solved.matches,
// solved.camera0, solved.camera1).
NetworkInput MakeNetworkInput(const ImagePairResult& solved, const cv::Mat& image0,
                              const cv::Mat& image1, const Camera& camera0, const Camera& camera1,
                              int rot0, int rot1, const cv::Size& network_size);

// The intrinsics of an image_size image's camera once the image is resized to network_size
// (each axis scaled on its own, pixel centres kept).
Camera NetworkCamera(const Camera& camera, const cv::Size& image_size,
                     const cv::Size& network_size);

// The network's images of *in and their intrinsics alone, as MakeNetworkInput makes them.
void SetNetworkImages(const cv::Mat& image0, const cv::Mat& image1, const Camera& camera0,
                      const Camera& camera1, int rot0, int rot1, const cv::Size& network_size,
                      NetworkInput* in);

// The solver's part of *in alone (status, theta_g, lambda_g, normalized, inlier), replaced: for
// inputs that have no images to solve from (generated correspondences). matches are in
// pixels of the images whose intrinsics are camera0/camera1, as EstimateGeometricPose saw them.
void SetNetworkGeometry(const GeometricPoseResult& solved, const Correspondences& matches,
                        const Camera& camera0, const Camera& camera1, NetworkInput* in);

}  // namespace uafusion
