// The geometric stage against PoseLib and OpenCV on identical real matches: the anchors of
// ../shared/data/sequences/*/anchors/ (SIFT matches in original-image pixels per pair, with
// PoseLib 3.0's and OpenCV's per-pair errors and times, see the README there). The solver runs on
// those matches with the original cameras, so its thresholds are in original-image pixels.
//
//   anchor_bench --set ../shared/data/sequences/dtu_scan24 [--set ...] [--ransac magsac,lo-ransac]
//                [--per-pair out.jsonl]
//
// Prints per set and method: failures, mean / median R and t errors (degrees), AUC@5/10/20 of
// max(err_R, err_t), median solver time, and against PoseLib the pairs worse by more than 2 deg
// and the failures where PoseLib kept 8 or more inliers. Validation data: nothing is tuned on it.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "uafusion/eval/pose_metrics.h"
#include "uafusion/features/match_import.h"
#include "uafusion/io/pairs_file.h"
#include "uafusion/pipeline/geometric_pose.h"
#include "uafusion/util/statistics.h"
#include "uafusion/util/timer.h"

using namespace uafusion;
namespace fs = std::filesystem;

namespace {

struct PairOutcome {
  bool ok = false;
  double err_R = 180.0, err_t = 180.0, ms = 0.0;
  int inliers = 0;
  int ransac_inliers = 0;       // ours only: after RANSAC + cheirality
  double ransac_err_R = 180.0;  // ours only: the RANSAC pose's errors, before refinement
  double ransac_err_t = 180.0;
  std::string status;  // ours only: GeometricStatus
  double Max() const { return std::max(err_R, err_t); }
};

// One anchor file (poselib_1px.jsonl or opencv.jsonl), by pair index.
std::vector<PairOutcome> ReadAnchor(const fs::path& path) {
  std::vector<PairOutcome> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const nlohmann::json j = nlohmann::json::parse(line);
    PairOutcome o;
    o.ok = j.at("ok").get<bool>();
    o.err_R = j.at("err_R").get<double>();
    o.err_t = j.at("err_t").get<double>();
    o.inliers = j.value("inliers", 0);
    o.ms = j.value("time_ms", 0.0);
    const size_t k = j.at("pair").get<size_t>();
    if (out.size() <= k) out.resize(k + 1);
    out[k] = o;
  }
  return out;
}

PairOutcome Solve(const PairRecord& r, const Correspondences& m, const GeometricPoseOptions& o) {
  const Timer timer;
  const GeometricPoseResult g = EstimateGeometricPose(m, r.camera0, r.camera1, o);
  PairOutcome out;
  out.ms = timer.ElapsedMs();
  out.ok = g.ok();
  out.inliers = g.num_inliers;
  out.ransac_inliers = g.num_ransac_inliers;
  out.status = ToString(g.status);
  RelativePose truth;
  truth.R = r.cam1_from_cam0.topLeftCorner<3, 3>();
  truth.t = r.cam1_from_cam0.topRightCorner<3, 1>().normalized();
  if (out.ok) {
    const PoseErrors e = ComputePoseErrors(g.pose, truth);
    out.err_R = e.rot_deg;
    out.err_t = e.trans_deg;
  }
  if (g.num_ransac_inliers > 0) {
    const PoseErrors e = ComputePoseErrors(g.ransac_pose, truth);
    out.ransac_err_R = e.rot_deg;
    out.ransac_err_t = e.trans_deg;
  }
  return out;
}

void PrintRow(const std::string& set, const std::string& method, const std::vector<PairOutcome>& v,
              const std::vector<PairOutcome>* poselib) {
  std::vector<double> R, t, worst, ms;
  int fail = 0, worse = 0, lost = 0;
  for (size_t k = 0; k < v.size(); ++k) {
    fail += !v[k].ok;
    R.push_back(v[k].err_R);
    t.push_back(v[k].err_t);
    worst.push_back(v[k].Max());
    ms.push_back(v[k].ms);
    if (poselib && k < poselib->size()) {
      worse += v[k].Max() > (*poselib)[k].Max() + 2.0;
      lost += !v[k].ok && (*poselib)[k].ok && (*poselib)[k].inliers >= 8;
    }
  }
  const std::vector<double> auc = PoseAuc(worst, {5.0, 10.0, 20.0});
  std::printf("| %s | %s | %d | %.2f / %.2f | %.2f / %.2f | %.1f / %.1f / %.1f | %.1f |",
              set.c_str(), method.c_str(), fail, Mean(R), Median(R), Mean(t), Median(t), auc[0],
              auc[1], auc[2], Median(ms));
  if (poselib)
    std::printf(" %d | %d |\n", worse, lost);
  else
    std::printf(" | |\n");
}

// One JSON line per pair for --per-pair: ours beside PoseLib's, to trace the tails.
void WritePerPair(std::ofstream& out, const std::string& set, const std::string& method,
                  const std::vector<PairOutcome>& ours, const std::vector<PairOutcome>& poselib) {
  for (size_t k = 0; k < ours.size(); ++k) {
    const PairOutcome& o = ours[k];
    nlohmann::json j = {{"set", set},
                        {"method", method},
                        {"pair", k},
                        {"status", o.status},
                        {"err_R", o.err_R},
                        {"err_t", o.err_t},
                        {"inliers", o.inliers},
                        {"ransac_inliers", o.ransac_inliers},
                        {"ransac_err_R", o.ransac_err_R},
                        {"ransac_err_t", o.ransac_err_t},
                        {"ms", o.ms}};
    if (k < poselib.size())
      j["poselib"] = {{"err_R", poselib[k].err_R},
                      {"err_t", poselib[k].err_t},
                      {"inliers", poselib[k].inliers}};
    out << j.dump() << '\n';
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The geometric stage against PoseLib and OpenCV on identical real matches"};
  std::vector<std::string> sets;
  std::string methods = "magsac,lo-ransac";
  double threshold = GeometricPoseOptions{}.ransac.threshold_px;
  int min_iterations = GeometricPoseOptions{}.ransac.min_iterations;
  int max_iterations = GeometricPoseOptions{}.ransac.lo_max_iterations;
  app.add_option("--set", sets, "A sequence folder with pairs_with_gt.txt and anchors/")
      ->required();
  app.add_option("--ransac", methods, "Comma-separated RANSAC methods to run")
      ->capture_default_str();
  app.add_option("--threshold", threshold, "RANSAC threshold, original-image pixels")
      ->capture_default_str();
  app.add_option("--min-iterations", min_iterations, "lo-ransac: samples drawn at least")
      ->capture_default_str();
  app.add_option("--max-iterations", max_iterations, "lo-ransac: samples drawn at most")
      ->capture_default_str();
  std::string per_pair_path;
  app.add_option("--per-pair", per_pair_path,
                 "Write one JSON line per pair and method (ours, the RANSAC pose's, PoseLib's)");
  CLI11_PARSE(app, argc, argv);
  std::ofstream per_pair;
  if (!per_pair_path.empty()) {
    per_pair.open(per_pair_path);
    if (!per_pair) {
      std::fprintf(stderr, "anchor_bench: cannot write %s\n", per_pair_path.c_str());
      return 1;
    }
  }
  std::printf(
      "| set | method | fail | R mean / median | t mean / median | AUC@5 / 10 / 20 | median ms | "
      "worse than PoseLib by > 2 deg | failed where PoseLib kept >= 8 |\n|---|---|---|---|---|---|"
      "---|---|---|\n");
  for (const std::string& set : sets) {
    const fs::path dir(set);
    std::string error;
    const auto pairs = ReadPairsFile((dir / "pairs_with_gt.txt").string(), &error);
    if (!pairs) {
      std::fprintf(stderr, "anchor_bench: %s\n", error.c_str());
      return 1;
    }
    const std::string name = dir.filename().string();
    const std::vector<PairOutcome> poselib = ReadAnchor(dir / "anchors" / "poselib_1px.jsonl");
    PrintRow(name, "PoseLib 1 px (anchor)", poselib, nullptr);
    PrintRow(name, "OpenCV (anchor)", ReadAnchor(dir / "anchors" / "opencv.jsonl"), &poselib);
    std::stringstream list(methods);
    std::string method;
    while (std::getline(list, method, ',')) {
      GeometricPoseOptions o;
      const auto m = RansacMethodFromString(method);
      if (!m) {
        std::fprintf(stderr, "anchor_bench: unknown --ransac '%s'\n", method.c_str());
        return 1;
      }
      o.ransac.method = *m;
      o.ransac.threshold_px = threshold;
      o.ransac.min_iterations = min_iterations;
      o.ransac.lo_max_iterations = max_iterations;
      std::vector<PairOutcome> ours;
      for (size_t k = 0; k < pairs->size(); ++k) {
        char file[32];
        std::snprintf(file, sizeof file, "%03zu.txt", k);
        const auto matches = ReadMatchesText((dir / "anchors" / "matches" / file).string(), &error);
        ours.push_back(matches ? Solve((*pairs)[k], *matches, o) : PairOutcome{});
      }
      PrintRow(name, "uafusion " + method, ours, &poselib);
      if (per_pair.is_open()) WritePerPair(per_pair, name, method, ours, poselib);
    }
  }
  return 0;
}
