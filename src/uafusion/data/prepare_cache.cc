#include "uafusion/data/prepare_cache.h"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "uafusion/features/image_loading.h"
#include "uafusion/io/pair_images.h"
#include "uafusion/pipeline/network_input.h"
#include "uafusion/util/atomic_file.h"
#include "uafusion/util/timer.h"

namespace uafusion {

namespace fs = std::filesystem;

void CacheBuildOptions::Check() const {
  if (width < 8 || height < 8) throw std::invalid_argument("CacheBuildOptions: image under 8 px");
  if (num_threads < 1) throw std::invalid_argument("CacheBuildOptions: num_threads < 1");
  if (num_shards < 1 || shard < 0 || shard >= num_shards)
    throw std::invalid_argument("CacheBuildOptions: shard must be in [0, num_shards)");
  if (deflate < 0 || deflate > 9)
    throw std::invalid_argument("CacheBuildOptions: deflate in [0, 9]");
  if (rows_per_part < 1) throw std::invalid_argument("CacheBuildOptions: rows_per_part < 1");
}

void PrepareOptions::Check() const {
  CacheBuildOptions::Check();
  pipeline.Check();
}

std::optional<CachedPair> PreparePair(const PairRecord& rec, int64_t index, const PrepareOptions& o,
                                      std::string* error) {
  for (const std::string* name : {&rec.image0, &rec.image1})
    if (!IsCacheableName(*name)) {
      *error = "an image name of " + std::to_string(name->size()) + " bytes: a cache stores " +
               std::to_string(kMaxCachedNameBytes) + " at most, and no NUL";
      return std::nullopt;
    }
  const auto img0 = ReadPairImage(rec, 0, error);
  if (!img0) return std::nullopt;
  const auto img1 = ReadPairImage(rec, 1, error);
  if (!img1) return std::nullopt;
  const ImagePairResult r = SolveImagePair(*img0, *img1, rec.camera0, rec.camera1, o.pipeline,
                                           nullptr, rec.rot0, rec.rot1);
  return CachedPairFromSolution(rec, index, *img0, *img1, r, o.width, o.height);
}

CachedPair CachedPairFromSolution(const PairRecord& rec, int64_t index, const cv::Mat& img0,
                                  const cv::Mat& img1, const ImagePairResult& r, int width,
                                  int height) {
  CachedPair p;
  SetNetworkImages(img0, img1, rec.camera0, rec.camera1, rec.rot0, rec.rot1,
                   cv::Size(width, height), &p);
  SetCachedSolution(r.geometric, r.matches, r.camera0, r.camera1, &p);
  // t as given (metric), turned with the images like R.
  SetCachedGroundTruth(GroundTruthPose(rec),
                       RotatePoseInplane(rec.cam1_from_cam0, rec.rot0, rec.rot1).t, &p);
  p.index = index;
  p.image0 = rec.image0;
  p.image1 = rec.image1;
  return p;
}

namespace {

fs::path PartPath(const fs::path& dir, int64_t index) {
  return dir / (std::to_string(index) + ".h5");
}

// What earlier runs finished: the rows in OUT and in the whole parts of OUT.parts.
struct DoneBefore {
  bool have_out = false;
  int64_t out_rows = 0;
  std::set<int64_t> indices;
  std::vector<std::string> part_files;
};

// The rows in OUT, which must have this run's image size.
bool FindDoneInOut(const std::string& out, const CacheBuildOptions& o, DoneBefore* done,
                   std::string* error) {
  done->have_out = fs::exists(out);
  if (!done->have_out) return true;
  auto existing = TrainingCacheReader::Open(out, error);
  if (!existing) return false;
  if (existing->width() != o.width || existing->height() != o.height) {
    *error = out + ": exists with image size " + std::to_string(existing->width()) + "x" +
             std::to_string(existing->height()) + "; remove it or give the same --width/--height";
    return false;
  }
  done->out_rows = existing->size();
  for (int64_t i : existing->Indices()) done->indices.insert(i);
  return true;
}

// The rows of the whole parts (a part holds up to rows_per_part rows, so its rows are read, not
// its name). Temporaries (TemporaryPathFor) are half-written, and a part that does not open was
// not written by this code: both are removed, so their rows are made again.
void FindDoneInParts(const fs::path& parts, DoneBefore* done) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(parts)) {
    const std::string name = e.path().filename().string();
    std::string why;
    const auto part = name.size() > 3 && name.compare(name.size() - 3, 3, ".h5") == 0
                          ? TrainingCacheReader::Open(e.path().string(), &why)
                          : std::nullopt;
    if (!part) {
      fs::remove(e.path(), ec);
      continue;
    }
    for (int64_t i : part->Indices()) done->indices.insert(i);
    done->part_files.push_back(e.path().string());
  }
}

// The shard's rows not done before, counting the shard's rows and those done in *report.
std::vector<int64_t> RowsToDo(int64_t count, const CacheBuildOptions& o,
                              const std::set<int64_t>& done, PrepareReport* report) {
  std::vector<int64_t> todo;
  for (int64_t i = 0; i < count; ++i) {
    if (i % o.num_shards != o.shard) continue;
    ++report->in_shard;
    if (done.count(i))
      ++report->already_done;
    else
      todo.push_back(i);
  }
  return todo;
}

// A cache of the rows at path, whole or absent.
bool WritePart(const std::vector<CachedPair>& rows, const fs::path& path,
               const CacheBuildOptions& o, std::string* error) {
  auto write = [&](const std::string& tmp, std::string* why) {
    auto w = TrainingCacheWriter::Create(tmp, o.width, o.height, o.source, o.deflate, why);
    if (!w) return false;
    bool ok = true;
    for (const CachedPair& row : rows) ok = ok && w->Append(row);
    ok = w->Close() && ok;
    if (!ok) *why = "an HDF5 write failed (disk full?)";
    return ok;
  };
  return WriteFileAtomically(path.string(), "a part of the cache", write, error);
}

// The rows of one block of the rows to do, made one after another by one worker.
struct Block {
  std::vector<CachedPair> rows;  // made, in index order
  int not_made = 0;              // rows the producer made none of
  std::string first_error;       // its error for the first of those
};

// The pool that makes the rows to do, a block of up to rows_per_part rows into each part. Workers
// take the next block; the report, the list of parts and the first write error are shared under
// the mutex.
class PartsPool {
 public:
  PartsPool(const CacheRowProducer& produce, std::vector<int64_t> todo, fs::path parts,
            const CacheBuildOptions& o, const CacheProgress& progress, PrepareReport* report,
            std::vector<std::string>* part_files)
      : produce_(produce),
        todo_(std::move(todo)),
        parts_(std::move(parts)),
        o_(o),
        progress_(progress),
        report_(report),
        part_files_(part_files) {}

  // The calling thread is one of the workers, so a progress callback that throws (a kill, in
  // the tests) leaves from here. false with *error when a part could not be written.
  bool Run(std::string* error) {
    std::vector<std::thread> pool;
    for (int t = 1; t < o_.num_threads; ++t) pool.emplace_back([this] { Work(); });
    Work();
    for (auto& t : pool) t.join();
    *error = write_error_;
    return write_error_.empty();
  }

 private:
  void Work() {
    const size_t n = static_cast<size_t>(o_.rows_per_part);
    for (size_t k; (k = next_.fetch_add(n)) < todo_.size();) {
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (!write_error_.empty()) return;
      }
      const Block block = Make(k, std::min(k + n, todo_.size()));
      std::string error;
      // Named by its first row: a row in a part is never made again, so no name is reused.
      const fs::path path = block.rows.empty() ? fs::path() : PartPath(parts_, block.rows[0].index);
      const bool written = block.rows.empty() || WritePart(block.rows, path, o_, &error);
      Record(block, path, written, error);
    }
  }

  Block Make(size_t begin, size_t end) const {
    Block b;
    for (size_t k = begin; k < end; ++k) {
      std::string error;
      std::optional<CachedPair> row = produce_(todo_[k], &error);
      if (row && row->index != todo_[k])
        throw std::logic_error("BuildCacheResumably: the producer made row " +
                               std::to_string(row->index) + " for " + std::to_string(todo_[k]));
      if (row) {
        b.rows.push_back(std::move(*row));
      } else if (b.not_made++ == 0) {
        b.first_error = error;
      }
    }
    return b;
  }

  // The block, written to path or not (error says why).
  void Record(const Block& b, const fs::path& path, bool written, const std::string& error) {
    std::lock_guard<std::mutex> lock(mu_);
    PrepareReport& r = *report_;
    if (!written) {
      if (write_error_.empty()) write_error_ = error;
      return;
    }
    int done = r.already_done + r.processed + r.image_errors;
    if (r.image_errors == 0 && b.not_made > 0) r.first_image_error = b.first_error;
    r.image_errors += b.not_made;
    r.processed += static_cast<int>(b.rows.size());
    if (!b.rows.empty()) part_files_->push_back(path.string());
    // One call a row, so a caller sees every count (and a kill in the tests stops at a row).
    for (const CachedPair& row : b.rows) {
      r.geometry_failed += !row.geometry_ok();
      if (progress_) progress_(++done, r.in_shard, row.geometry_ok() ? "ok" : "geometry failed");
    }
    for (int i = 0; i < b.not_made; ++i)
      if (progress_) progress_(++done, r.in_shard, "not made");
  }

  const CacheRowProducer& produce_;
  const std::vector<int64_t> todo_;
  const fs::path parts_;
  const CacheBuildOptions& o_;
  const CacheProgress& progress_;
  PrepareReport* report_;
  std::vector<std::string>* part_files_;
  std::atomic<size_t> next_{0};
  std::mutex mu_;
  std::string write_error_;
};

// OUT and the parts merged into OUT (replaced whole; left as it is when no part is new), then
// the merged parts removed, and their folder unless rows not made are left for a later run.
bool MergeParts(const std::string& out, const fs::path& parts, const DoneBefore& done,
                const std::vector<std::string>& part_files, const CacheBuildOptions& o,
                PrepareReport* report, std::string* error) {
  report->cache_pairs = done.out_rows;
  if (!part_files.empty()) {
    std::vector<std::string> inputs = part_files;
    if (done.have_out) inputs.insert(inputs.begin(), out);
    const auto n = MergeTrainingCaches(inputs, out, o.deflate, error);
    if (!n) return false;
    report->cache_pairs = *n;
  }
  std::error_code ec;
  if (report->image_errors == 0)
    fs::remove_all(parts, ec);
  else
    for (const std::string& f : part_files) fs::remove(f, ec);  // merged; keep the folder
  return true;
}

}  // namespace

std::optional<PrepareReport> BuildCacheResumably(int64_t count, const CacheRowProducer& produce,
                                                 const std::string& out, const CacheBuildOptions& o,
                                                 const CacheProgress& progress,
                                                 std::string* error) {
  o.Check();
  const Timer timer;
  PrepareReport report;
  const fs::path parts = out + ".parts";
  std::error_code ec;
  // A device (/dev/full) or a folder is no place for a cache: it is made in OUT.parts/ and then
  // renamed to OUT. Refused before any pair is solved.
  const fs::file_status st = fs::status(out, ec);
  if (!ec && fs::exists(st) && !fs::is_regular_file(st)) {
    *error = out + ": not a regular file (a cache is written into OUT.parts/, then renamed to OUT)";
    return std::nullopt;
  }
  fs::create_directories(parts, ec);
  if (ec) {
    *error = parts.string() + ": cannot create (" + ec.message() + ")";
    return std::nullopt;
  }
  DoneBefore done;
  if (!FindDoneInOut(out, o, &done, error)) return std::nullopt;
  FindDoneInParts(parts, &done);
  std::vector<std::string> part_files = done.part_files;
  PartsPool pool(produce, RowsToDo(count, o, done.indices, &report), parts, o, progress, &report,
                 &part_files);
  if (!pool.Run(error)) return std::nullopt;
  if (!MergeParts(out, parts, done, part_files, o, &report, error)) return std::nullopt;
  report.seconds = timer.ElapsedSeconds();
  return report;
}

std::optional<PrepareReport> PrepareCache(const std::vector<PairRecord>& pairs,
                                          const std::string& out, const PrepareOptions& o,
                                          const CacheProgress& progress, std::string* error) {
  o.Check();
  const auto produce = [&](int64_t index, std::string* why) {
    return PreparePair(pairs[index], index, o, why);
  };
  return BuildCacheResumably(static_cast<int64_t>(pairs.size()), produce, out, o, progress, error);
}

}  // namespace uafusion
