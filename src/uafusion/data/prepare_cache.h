// Resumable, sharded, parallel building of a training cache (data/training_cache.h) from any row
// producer (BuildCacheResumably), and `uafusion prepare` on it: the front end and the geometric
// solver once per pair of images (PrepareCache).
//
// Resumable: the finished rows are first written to part files OUT.parts/<index>.h5, a part
// holding up to rows_per_part rows and named by its first row's index, each written to a
// temporary name, then renamed, so a part is whole or absent. A killed run, started again, skips
// every row that is in a part (or already in OUT) and loses nothing written. When the shard's
// rows are all done, OUT and the parts are merged into OUT and the parts removed.
// Sharded: --shard K/N takes the rows with index % N == K; the N outputs merge into one cache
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

// What building a cache needs besides its rows.
struct CacheBuildOptions {
  int width = 256;        // network image width
  int height = 192;       // network image height (the paper's 192x256)
  int num_threads = 2;    // rows made in parallel
  int shard = 0;          // this job's shard, in [0, num_shards)
  int num_shards = 1;     // how many jobs split the rows
  int deflate = 1;        // HDF5 deflate level of the images and matches, 0 to 9
  int rows_per_part = 1;  // rows a worker writes into one part file: 1 where a row takes seconds
                          // (a kill loses at most a row a thread), more where rows take
                          // milliseconds and a file per row would cost more than the row
  std::string source;     // recorded in the cache (the pairs file, dataset spec, generator)

  // Throws std::invalid_argument naming the field.
  void Check() const;
};

struct PrepareOptions : CacheBuildOptions {
  ImagePairOptions pipeline;  // front end, RANSAC, BA, uncertainty

  void Check() const;
};

struct PrepareReport {
  int in_shard = 0;               // rows this shard owns
  int already_done = 0;           // found in OUT or OUT.parts at the start
  int processed = 0;              // made and written in this run
  int geometry_failed = 0;        // of those, kept with status != 0 and lambda_g = 0
  int image_errors = 0;           // not cached: the producer made no row (prepare: an image did not
                                  // read; run again after fixing)
  std::string first_image_error;  // the producer's error of the first of those
  int64_t cache_pairs = 0;        // pairs in OUT at the end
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

// Row `index` of a cache, its CachedPair::index set to index; nullopt with *error when its input
// is unusable (the row is left out and made again by a later run). Called from the worker
// threads at once, so it must be safe to call concurrently.
using CacheRowProducer =
    std::function<std::optional<CachedPair>(int64_t index, std::string* error)>;
// progress(done, total, status), status "ok", "geometry failed" or "not made": called for each
// row once it is written (or not made), from the worker threads (serialized).
using CacheProgress = std::function<void(int, int, const std::string&)>;

// The rows [0, count) of options' shard, made by produce on options.num_threads threads, into the
// cache OUT, resumably (see the top of this file). nullopt with *error when OUT or its parts
// cannot be written or read, or OUT holds another image size.
std::optional<PrepareReport> BuildCacheResumably(int64_t count, const CacheRowProducer& produce,
                                                 const std::string& out,
                                                 const CacheBuildOptions& options,
                                                 const CacheProgress& progress, std::string* error);

// BuildCacheResumably over the pairs, each row made by PreparePair.
std::optional<PrepareReport> PrepareCache(const std::vector<PairRecord>& pairs,
                                          const std::string& out, const PrepareOptions& options,
                                          const CacheProgress& progress, std::string* error);

}  // namespace uafusion
