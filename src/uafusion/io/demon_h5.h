// DeMoN's test files (sun3d_test.h5, rgbd_test.h5, mvs_test.h5, scenes11_test.h5): one group per
// sample, each with frames/t0/v0 and frames/t0/v1 holding
//   image   1-D int8, the bytes of a WebP file;
//   depth   1-D int8, an LZ4 block of float16 (attribute extents = [h, w]);
//   camera  17 doubles [fx fy skew cx cy r11 r21 r31 r12 r22 r32 r13 r23 r33 tx ty tz], R
//           column-major, (R, t) = cam_from_world.
// The pair's ground truth is cam1_from_cam0 = (R1 R0^T, t1 - R1 R0^T t0), as DeMoN computes it.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "uafusion/io/pairs_file.h"

namespace uafusion {

// Samples in increasing group-name order (h5py's order); groups named ".*" are skipped. Each
// record's container is `path`, and image0/image1 are the view groups. nullopt with *error
// naming the file and the group on bad input.
std::optional<std::vector<PairRecord>> ReadDemonH5(const std::string& path, std::string* error);

// Empty when libhdf5 reads the whole file (ReadDemonH5, then every view's image and depth)
// without crashing, else why not: a damaged file can crash libhdf5 1.10 (SIGSEGV in H5Literate),
// so the reading runs first in a child process (util/child_process.h). Before any thread starts.
std::string DemonH5CrashProblem(const std::string& path);

// The view's WebP image as 8-bit BGR.
std::optional<cv::Mat> ReadDemonImage(const std::string& path, const std::string& view_group,
                                      std::string* error);
// The view's depth (CV_32F, as stored: NaN or 0 where invalid).
std::optional<cv::Mat> ReadDemonDepth(const std::string& path, const std::string& view_group,
                                      std::string* error);

}  // namespace uafusion
