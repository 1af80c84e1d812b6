// Readers for datasets with ground-truth poses. Each yields pairs in the same form as the pairs
// file (PairRecord: image paths, K0, K1, T_0to1 = cam1_from_cam0), so `uafusion eval` treats
// them all alike. A spec names the reader and its root, with options after commas:
//   tum:DIR[,gap=N][,stride=N][,max_dt=S][,K=fx:fy:cx:cy]   rgb.txt + groundtruth.txt
//   kitti:SEQDIR[,gap=N][,stride=N][,poses=FILE]             calib.txt, image_0/, poses
//   colmap:MODELDIR[,images=DIR][,min_covisible=N][,pairs=FILE]   cameras.txt + images.txt
//   pairs:FILE                                               the SuperGlue pairs file
//   demon-h5:FILE                                            DeMoN's test h5 (io/demon_h5.h)
//   scannet-banet:LIST,root=DIR[,width=W][,height=H]         BA-Net's ScanNet split
//                                                            (io/scannet_banet.h)
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "uafusion/io/pairs_file.h"

namespace uafusion {

// nullopt with *error naming the file and the record (line) on bad input.
std::optional<std::vector<PairRecord>> ReadDataset(const std::string& spec, std::string* error);

struct TumOptions {
  int gap = 10;                  // frames between the two images of a pair
  int stride = 10;               // frames between consecutive pairs
  double max_dt = 0.02;          // largest image-to-groundtruth timestamp difference, seconds
  std::optional<Camera> camera;  // default: from the folder name (freiburg1/2/3)
};
std::optional<std::vector<PairRecord>> ReadTum(const std::string& dir, const TumOptions& options,
                                               std::string* error);

struct KittiOptions {
  int gap = 1;             // frames between the two images of a pair
  int stride = 1;          // frames between consecutive pairs
  std::string poses_file;  // default: SEQDIR/poses.txt, else SEQDIR/../../poses/SEQ.txt
};
std::optional<std::vector<PairRecord>> ReadKitti(const std::string& seq_dir,
                                                 const KittiOptions& options, std::string* error);

struct ColmapOptions {
  std::string images_dir;  // default: MODELDIR/../images, else MODELDIR/../../images
  int min_covisible = 50;  // pairs by co-visibility: shared 3D points at least this many
  int max_pairs = 10000;   // keep the most co-visible pairs up to this many
  std::string pairs_file;  // instead of co-visibility: "name0 name1" per line
};
std::optional<std::vector<PairRecord>> ReadColmap(const std::string& model_dir,
                                                  const ColmapOptions& options, std::string* error);

}  // namespace uafusion
