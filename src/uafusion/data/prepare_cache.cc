#include "uafusion/data/prepare_cache.h"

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

void PrepareOptions::Check() const {
  if (width < 8 || height < 8) throw std::invalid_argument("PrepareOptions: image under 8 px");
  if (num_threads < 1) throw std::invalid_argument("PrepareOptions: num_threads < 1");
  if (num_shards < 1 || shard < 0 || shard >= num_shards)
    throw std::invalid_argument("PrepareOptions: shard must be in [0, num_shards)");
  if (deflate < 0 || deflate > 9) throw std::invalid_argument("PrepareOptions: deflate in [0, 9]");
  pipeline.Check();
}

std::optional<CachedPair> PreparePair(const PairRecord& rec, int64_t index, const PrepareOptions& o,
                                      std::string* error) {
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
  static_cast<NetworkInput&>(p) = MakeNetworkInput(r, img0, img1, rec.camera0, rec.camera1,
                                                   rec.rot0, rec.rot1, cv::Size(width, height));
  p.index = index;
  p.image0 = rec.image0;
  p.image1 = rec.image1;
  p.camera0 = r.camera0;
  p.camera1 = r.camera1;
  const GeometricPoseResult& g = r.geometric;
  if (g.ok()) p.covariance_g = g.uncertainty.covariance;
  const RelativePose gt = GroundTruthPose(rec);
  p.theta_gt = ThetaFromPose(gt);
  p.cam1_from_cam0.topLeftCorner<3, 3>() = gt.R;
  p.cam1_from_cam0.topRightCorner<3, 1>() =
      RotatePoseInplane(rec.cam1_from_cam0, rec.rot0, rec.rot1).t;  // metric, as given
  for (size_t i = 0; i < r.matches.size(); ++i) {
    const Eigen::Vector2d a = r.matches.x0[i], b = r.matches.x1[i];
    p.px.emplace_back(a.x(), a.y(), b.x(), b.y());
    p.score.push_back(i < r.matches.score.size() ? static_cast<float>(r.matches.score[i]) : 1.0f);
  }
  p.report = MakeReportRow(g);
  return p;
}

namespace {

using Progress = std::function<void(int, int, const std::string&)>;

fs::path PartPath(const fs::path& dir, int64_t index) {
  return dir / (std::to_string(index) + ".h5");
}

// What earlier runs finished: the pairs in OUT and in the whole parts of OUT.parts.
struct DoneBefore {
  bool have_out = false;
  std::set<int64_t> indices;
  std::vector<std::string> part_files;
};

// The pairs in OUT, which must have this run's image size.
bool FindDoneInOut(const std::string& out, const PrepareOptions& o, DoneBefore* done,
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
  for (int64_t i : existing->Indices()) done->indices.insert(i);
  return true;
}

// The whole parts; temporaries (TemporaryPathFor) are half-written and removed.
void FindDoneInParts(const fs::path& parts, DoneBefore* done) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(parts)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0) {
      fs::remove(e.path(), ec);
      continue;
    }
    try {
      done->indices.insert(std::stoll(name));
      done->part_files.push_back(e.path().string());
    } catch (const std::exception&) {
    }
  }
}

// The shard's pairs not done before, counting the shard's pairs and those done in *report.
std::vector<int64_t> PairsToDo(size_t num_pairs, const PrepareOptions& o,
                               const std::set<int64_t>& done, PrepareReport* report) {
  std::vector<int64_t> todo;
  for (int64_t i = 0; i < static_cast<int64_t>(num_pairs); ++i) {
    if (i % o.num_shards != o.shard) continue;
    ++report->in_shard;
    if (done.count(i))
      ++report->already_done;
    else
      todo.push_back(i);
  }
  return todo;
}

// A one-pair cache at path, whole or absent.
bool WritePart(const CachedPair& pair, const fs::path& path, const PrepareOptions& o,
               std::string* error) {
  auto write = [&](const std::string& tmp, std::string* why) {
    auto w = TrainingCacheWriter::Create(tmp, o.width, o.height, o.source, o.deflate, why);
    if (!w) return false;
    const bool ok = w->Append(pair);
    w->Close();
    if (!ok) *why = "an HDF5 write failed (disk full?)";
    return ok;
  };
  return WriteFileAtomically(path.string(), "a part of the cache", write, error);
}

// The pool that solves the pairs to do, each into its part. Workers take the next pair; the
// report, the list of parts and the first write error are shared under the mutex.
class PartsPool {
 public:
  PartsPool(const std::vector<PairRecord>& pairs, std::vector<int64_t> todo, fs::path parts,
            const PrepareOptions& o, const Progress& progress, PrepareReport* report,
            std::vector<std::string>* part_files)
      : pairs_(pairs),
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
    for (size_t k; (k = next_.fetch_add(1)) < todo_.size();) {
      {
        std::lock_guard<std::mutex> lock(mu_);
        if (!write_error_.empty()) return;
      }
      const int64_t index = todo_[k];
      std::string error;
      const auto pair = PreparePair(pairs_[index], index, o_, &error);
      const bool written = pair && WritePart(*pair, PartPath(parts_, index), o_, &error);
      Record(index, pair, written, error);
    }
  }

  // pair: nullopt when an image did not read (error says which); else written to its part or
  // not (error says why).
  void Record(int64_t index, const std::optional<CachedPair>& pair, bool written,
              const std::string& error) {
    std::lock_guard<std::mutex> lock(mu_);
    PrepareReport& r = *report_;
    if (!pair) {
      ++r.image_errors;
      if (r.first_image_error.empty()) r.first_image_error = error;
    } else if (!written) {
      if (write_error_.empty()) write_error_ = error;
    } else {
      ++r.processed;
      r.geometry_failed += !pair->geometry_ok();
      part_files_->push_back(PartPath(parts_, index).string());
    }
    const char* status = !pair ? "image error" : pair->geometry_ok() ? "ok" : "geometry failed";
    if (progress_) progress_(r.already_done + r.processed + r.image_errors, r.in_shard, status);
  }

  const std::vector<PairRecord>& pairs_;
  const std::vector<int64_t> todo_;
  const fs::path parts_;
  const PrepareOptions& o_;
  const Progress& progress_;
  PrepareReport* report_;
  std::vector<std::string>* part_files_;
  std::atomic<size_t> next_{0};
  std::mutex mu_;
  std::string write_error_;
};

// OUT and the parts merged into OUT (replaced whole), then the merged parts removed, and their
// folder unless pairs with image errors are left for a later run.
bool MergeParts(const std::string& out, const fs::path& parts, const DoneBefore& done,
                const std::vector<std::string>& part_files, const PrepareOptions& o,
                PrepareReport* report, std::string* error) {
  std::vector<std::string> inputs = part_files;
  if (done.have_out) inputs.insert(inputs.begin(), out);
  if (!inputs.empty()) {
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

std::optional<PrepareReport> PrepareCache(const std::vector<PairRecord>& pairs,
                                          const std::string& out, const PrepareOptions& o,
                                          const Progress& progress, std::string* error) {
  o.Check();
  const Timer timer;
  PrepareReport report;
  const fs::path parts = out + ".parts";
  std::error_code ec;
  fs::create_directories(parts, ec);
  if (ec) {
    *error = parts.string() + ": cannot create (" + ec.message() + ")";
    return std::nullopt;
  }
  DoneBefore done;
  if (!FindDoneInOut(out, o, &done, error)) return std::nullopt;
  FindDoneInParts(parts, &done);
  std::vector<std::string> part_files = done.part_files;
  PartsPool pool(pairs, PairsToDo(pairs.size(), o, done.indices, &report), parts, o, progress,
                 &report, &part_files);
  if (!pool.Run(error)) return std::nullopt;
  if (!MergeParts(out, parts, done, part_files, o, &report, error)) return std::nullopt;
  report.seconds = timer.ElapsedSeconds();
  return report;
}

}  // namespace uafusion
