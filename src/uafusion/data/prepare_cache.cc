#include "uafusion/data/prepare_cache.h"

#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>
#include <thread>

#include "uafusion/features/image_loading.h"
#include "uafusion/io/pair_images.h"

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

namespace {

// The image and K after rot quarter turns, then resized to width x height (pixel centres kept).
void ToNetwork(const cv::Mat& bgr, const Camera& camera, int rot, int width, int height,
               cv::Mat* rgb, Camera* net_camera) {
  const PreparedImage r = PrepareImage(bgr, camera, rot, 0);
  const double sx = static_cast<double>(width) / r.image.cols,
               sy = static_cast<double>(height) / r.image.rows;
  cv::Mat small;
  cv::resize(r.image, small, cv::Size(width, height), 0, 0, cv::INTER_AREA);
  if (small.channels() == 1) cv::cvtColor(small, small, cv::COLOR_GRAY2BGR);
  cv::cvtColor(small, *rgb, cv::COLOR_BGR2RGB);
  *net_camera = Camera{r.camera.fx * sx, r.camera.fy * sy, (r.camera.cx + 0.5) * sx - 0.5,
                       (r.camera.cy + 0.5) * sy - 0.5};
}

fs::path PartPath(const fs::path& dir, int64_t index) {
  return dir / (std::to_string(index) + ".h5");
}

}  // namespace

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
  p.index = index;
  p.image0 = rec.image0;
  p.image1 = rec.image1;
  const GeometricPoseResult& g = r.geometric;
  p.status = static_cast<int>(g.status);
  ToNetwork(img0, rec.camera0, rec.rot0, width, height, &p.net_image0, &p.net_camera0);
  ToNetwork(img1, rec.camera1, rec.rot1, width, height, &p.net_image1, &p.net_camera1);
  p.camera0 = r.camera0;
  p.camera1 = r.camera1;
  if (g.ok()) {
    p.theta_g = g.theta;
    p.lambda_g = g.uncertainty.inverse_variances;
    p.covariance_g = g.uncertainty.covariance;
  }  // else lambda_g stays 0: the network takes over there
  const RelativePose gt = GroundTruthPose(rec);
  p.theta_gt = ThetaFromPose(gt);
  p.T_0to1.topLeftCorner<3, 3>() = gt.R;
  p.T_0to1.topRightCorner<3, 1>() =
      RotatePoseInplane(rec.T_0to1, rec.rot0, rec.rot1).t;  // metric, as given
  for (size_t i = 0; i < r.matches.size(); ++i) {
    const Eigen::Vector2d a = r.matches.x0[i], b = r.matches.x1[i];
    const Eigen::Vector2d na = r.camera0.Normalize(a), nb = r.camera1.Normalize(b);
    p.px.emplace_back(a.x(), a.y(), b.x(), b.y());
    p.normalized.emplace_back(na.x(), na.y(), nb.x(), nb.y());
    p.inlier.push_back(i < g.inlier_mask.size() && g.inlier_mask[i]);
    p.score.push_back(i < r.matches.score.size() ? static_cast<float>(r.matches.score[i]) : 1.0f);
  }
  const PoseUncertainty& u = g.uncertainty;
  p.report = {double(g.num_matches),
              double(g.num_ransac_inliers),
              double(g.num_inliers),
              double(g.reselect_rounds),
              double(g.ba_report.iterations),
              double(g.ba_report.converged),
              g.ba_report.final_cost,
              g.ba_report.final_rms_px,
              g.inlier_sigma_px,
              g.h_ratio,
              g.median_parallax_deg,
              double(static_cast<int>(g.configuration)),
              u.condition_number,
              double(u.ill_conditioned * 1 + u.points_ill_conditioned * 2 + u.rank_deficient * 4)};
  return p;
}

std::optional<PrepareReport> PrepareCache(
    const std::vector<PairRecord>& pairs, const std::string& out, const PrepareOptions& o,
    const std::function<void(int, int, const std::string&)>& progress, std::string* error) {
  o.Check();
  const auto t0 = std::chrono::steady_clock::now();
  PrepareReport report;
  const fs::path parts = out + ".parts";
  std::error_code ec;
  fs::create_directories(parts, ec);
  if (ec) {
    *error = parts.string() + ": cannot create (" + ec.message() + ")";
    return std::nullopt;
  }
  // What is done already: the pairs in OUT and the whole parts (temporaries are half-written).
  std::set<int64_t> done;
  const bool have_out = fs::exists(out);
  if (have_out) {
    auto existing = TrainingCacheReader::Open(out, error);
    if (!existing) return std::nullopt;
    if (existing->width() != o.width || existing->height() != o.height) {
      *error = out + ": exists with image size " + std::to_string(existing->width()) + "x" +
               std::to_string(existing->height()) + "; remove it or give the same --width/--height";
      return std::nullopt;
    }
    for (int64_t i : existing->Indices()) done.insert(i);
  }
  std::vector<std::string> part_files;
  for (const auto& e : fs::directory_iterator(parts)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0) {
      fs::remove(e.path(), ec);
      continue;
    }
    try {
      done.insert(std::stoll(name));
      part_files.push_back(e.path().string());
    } catch (const std::exception&) {
    }
  }
  std::vector<int64_t> todo;
  for (int64_t i = 0; i < static_cast<int64_t>(pairs.size()); ++i) {
    if (i % o.num_shards != o.shard) continue;
    ++report.in_shard;
    if (done.count(i))
      ++report.already_done;
    else
      todo.push_back(i);
  }
  std::atomic<size_t> next{0};
  std::mutex mu;
  std::string write_error;
  auto worker = [&] {
    for (size_t k; (k = next.fetch_add(1)) < todo.size();) {
      {
        std::lock_guard<std::mutex> lock(mu);
        if (!write_error.empty()) return;
      }
      const int64_t idx = todo[k];
      std::string err;
      const auto p = PreparePair(pairs[idx], idx, o, &err);
      std::string status;
      bool wrote = false;
      if (p) {
        const fs::path final_path = PartPath(parts, idx), tmp = final_path.string() + ".tmp";
        auto w = TrainingCacheWriter::Create(tmp, o.width, o.height, o.source, o.deflate, &err);
        wrote = w && w->Append(*p);
        if (w) w->Close();
        if (wrote) {
          std::error_code rename_ec;
          fs::rename(tmp, final_path, rename_ec);
          wrote = !rename_ec;
        }
        status = p->geometry_ok() ? "ok" : "geometry failed";
      }
      std::lock_guard<std::mutex> lock(mu);
      if (!p) {
        ++report.image_errors;
        if (report.first_image_error.empty()) report.first_image_error = err;
        status = "image error";
      } else if (!wrote) {
        write_error = parts.string() + ": cannot write a part (disk full?)";
      } else {
        ++report.processed;
        report.geometry_failed += !p->geometry_ok();
        part_files.push_back(PartPath(parts, idx).string());
      }
      if (progress)
        progress(report.already_done + report.processed + report.image_errors, report.in_shard,
                 status);
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < o.num_threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (!write_error.empty()) {
    *error = write_error;
    return std::nullopt;
  }
  // Merge OUT and the parts into OUT (through a temporary, so OUT is never half-written).
  std::vector<std::string> inputs = part_files;
  if (have_out) inputs.insert(inputs.begin(), out);
  const std::string tmp_out = out + ".merge.tmp";
  if (!inputs.empty()) {
    const auto n = MergeTrainingCaches(inputs, tmp_out, o.deflate, error);
    if (!n) return std::nullopt;
    fs::rename(tmp_out, out, ec);
    if (ec) {
      *error = out + ": cannot replace (" + ec.message() + ")";
      return std::nullopt;
    }
    report.cache_pairs = *n;
  }
  if (report.image_errors == 0)
    fs::remove_all(parts, ec);
  else
    for (const std::string& f : part_files) fs::remove(f, ec);  // merged; keep the folder
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace uafusion
