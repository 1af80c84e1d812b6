// The SuperGlue / LoFTR pairs file: one pair a line,
//   img0 img1 rot0 rot1 K0[9] K1[9] T_0to1[16]
// row-major, image paths relative to the file, T_0to1 = cam1_from_cam0 (x1 = R x0 + t),
// '#' lines are comments. The GT columns may be absent (a plain pairs list).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "uafusion/geometry/camera.h"

namespace uafusion {

struct PairRecord {
  int line = 0;        // line number in the file, from 1
  std::string image0;  // path resolved against the pairs file's folder
  std::string image1;
  int rot0 = 0, rot1 = 0;  // counter-clockwise quarter turns to apply before matching
  bool has_intrinsics = false;
  Camera camera0, camera1;
  bool has_ground_truth = false;
  Eigen::Matrix4d cam1_from_cam0 =
      Eigen::Matrix4d::Identity();  // x1 = R x0 + t (the file's T_0to1)
  // Non-empty: image0/image1 are view groups inside this HDF5 file (the DeMoN h5 layout).
  std::string container;
  // Non-zero: resize the image to this size before use; K0/K1 refer to the resized image.
  int resize_width = 0, resize_height = 0;
};

// What every reader's record must satisfy, checked in this one place (the pairs file and every
// dataset reader, after its own format checks): with intrinsics, valid cameras
// (Camera::IsValid); with ground truth, a finite rotation matrix (orthonormal to 1e-3, det > 0),
// the last row 0 0 0 1 and |t_i| <= 1e100 (beyond it the error norms overflow). Empty when it
// holds, else why not.
std::string PairRecordProblem(const PairRecord& r);

// nullopt with *error "FILE:LINE: why" on the first malformed line (never a partial list).
std::optional<std::vector<PairRecord>> ReadPairsFile(const std::string& path, std::string* error);

}  // namespace uafusion
