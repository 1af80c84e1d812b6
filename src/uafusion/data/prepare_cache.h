// `uafusion prepare`: runs the front end and the geometric solver once per pair and writes the
// training cache (data/training_cache.h).
//
// Resumable: each finished pair is first written alone to OUT.parts/<index>.h5 (to a temporary
// name, then renamed, so a part is whole or absent). A killed run, started again, skips every
// pair that has a part (or is already in OUT) and loses nothing finished. When the shard's pairs
// are all done, OUT and the parts are merged into OUT and the parts removed.
// Sharded: --shard K/N takes the pairs with index % N == K; the N outputs merge into one cache
// (MergeTrainingCaches).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "uafusion/data/training_cache.h"
#include "uafusion/io/pairs_file.h"
#include "uafusion/pipeline/image_pair_solver.h"

namespace uafusion {

struct PrepareOptions {
  int width = 256;            // network image width
  int height = 192;           // network image height (the paper's 192x256)
  int num_threads = 2;        // pairs solved in parallel
  int shard = 0;              // this job's shard, in [0, num_shards)
  int num_shards = 1;         // how many jobs split the pairs
  int deflate = 1;            // HDF5 deflate level of the images and matches, 0 to 9
  std::string source;         // recorded in the cache (the pairs file or dataset spec)
  ImagePairOptions pipeline;  // front end, RANSAC, BA, uncertainty

  void Check() const;
};

struct PrepareReport {
  int in_shard = 0;         // pairs this shard owns
  int already_done = 0;     // found in OUT or OUT.parts at the start
  int processed = 0;        // solved in this run
  int geometry_failed = 0;  // of those, kept with status != 0 and lambda_g = 0
  int image_errors = 0;     // not cached: an image did not read (run again after fixing)
  std::string first_image_error;
  int64_t cache_pairs = 0;  // pairs in OUT at the end
  double seconds = 0.0;
};

// A cache row from a pair already solved (r from SolveImagePair on img0/img1, the images as
// read, before rot0/rot1): its NetworkInput (MakeNetworkInput), the ground truth of the record,
// the matches in pixels and the report.
CachedPair CachedPairFromSolution(const PairRecord& record, int64_t index, const cv::Mat& img0,
                                  const cv::Mat& img1, const ImagePairResult& r, int width,
                                  int height);

// One pair through the pipeline into a cache row. nullopt with *error when an image does not
// read.
std::optional<CachedPair> PreparePair(const PairRecord& record, int64_t index,
                                      const PrepareOptions& options, std::string* error);

// progress(done, total, status) is called after each pair, from the worker threads (serialized).
// nullopt with *error when OUT or its parts cannot be written or read.
std::optional<PrepareReport> PrepareCache(
    const std::vector<PairRecord>& pairs, const std::string& out, const PrepareOptions& options,
    const std::function<void(int, int, const std::string&)>& progress, std::string* error);

}  // namespace uafusion
