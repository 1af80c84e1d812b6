// OpenCV SIFT features matched with Lowe's ratio test and a mutual nearest-neighbour check.
#pragma once

#include <cstddef>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "uafusion/features/correspondences.h"

namespace uafusion {

struct SiftMatcherOptions {
  int max_features = 8000;   // keep at most this many SIFT keypoints per image (0: all)
  double ratio = 0.8;        // Lowe's ratio: best / second-best descriptor distance below this
  bool mutual_check = true;  // keep a match only if it is the best in both directions
  double contrast_threshold = 0.04;  // OpenCV SIFT contrastThreshold (lower: more keypoints)
  bool root_sift = false;  // match RootSIFT descriptors (ToRootSift), as COLMAP does by default

  void Check() const;
};

struct SiftMatchResult {
  Correspondences matches;  // in pixels of the (possibly resized) images given; score: the ratio
                            // test's margin 1 - d1/d2, in [0, 1) (1 with no second neighbour)
  int num_keypoints0 = 0;   // keypoints found in image 0
  int num_keypoints1 = 0;   // keypoints found in image 1
  std::vector<Eigen::Vector2d> keypoints0, keypoints1;  // every keypoint found, pixels
  std::vector<int> match_of0;  // per keypoint of image 0: its match's index in keypoints1, or -1
                               // (SuperGlue's `matches`); matches follows this order
};

// The memory OpenCV's SIFT works in for one image of width x height pixels, in bytes: its scale
// space starts at the image doubled, in float, with 6 Gaussian and 5 difference-of-Gaussian images
// an octave (3 layers), and each octave a quarter of the one before: 4 w h pixels * 4 bytes * 11
// * 4/3, plus the grey and doubled inputs.
size_t SiftWorkingSetBytes(int width, int height);

// Prefaults the heap for MatchSift on these images (util/allocator_tuning.h: PrefaultHeap, a
// no-op unless the process keeps its freed memory): they run one after the other, so the larger
// one's working set serves both. Returns PrefaultHeap's bytes.
size_t PrefaultHeapForSift(const cv::Mat& image0, const cv::Mat& image1);

// The same for images of these sizes, with the page mapping on a thread of its own
// (StartPrefaultHeap): for a caller that has other work to do before the images are prepared.
size_t StartPrefaultHeapForSift(const cv::Size& size0, const cv::Size& size1);

// RootSIFT (Arandjelovic and Zisserman, CVPR 2012), in place, row by row: each descriptor divided
// by its L1 norm, then square-rooted. The Euclidean distance of two such rows is then the
// Hellinger distance of the histograms, sqrt(2 - 2 sum_i sqrt(a_i b_i)), which weighs a bin's
// difference by its size instead of letting the largest bins dominate. Each row ends with L2
// norm 1 (an all-zero row stays 0). CV_32F, one descriptor a row.
void ToRootSift(cv::Mat* descriptors);

// Images may be colour or grey, 8-bit.
SiftMatchResult MatchSift(const cv::Mat& image0, const cv::Mat& image1,
                          const SiftMatcherOptions& options);

}  // namespace uafusion
