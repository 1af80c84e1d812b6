// uafusion eval --pairs FILE [--method geometric[,opencv]] [--out results.jsonl] [--summary s.json]
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "network_flags.h"
#include "pipeline_flags.h"
#include "progress_bar.h"
#include "uafusion/data/prepare_cache.h"
#include "uafusion/eval/grouped_summary.h"
#include "uafusion/eval/pose_metrics.h"
#include "uafusion/features/image_loading.h"
#include "uafusion/io/dataset_readers.h"
#include "uafusion/io/pair_images.h"
#include "uafusion/io/pairs_file.h"
#include "uafusion/io/result_json.h"

namespace uafusion::cli {

namespace {

struct EvalArgs {
  std::string pairs, dataset, method = "geometric", out, summary;
  std::string group_by, metadata, report_md, report_csv, model;
  int max_pairs = 0;
  bool quiet = false;
  ImagePairOptions options;
  PipelineFlags flags;
};

#ifdef UAFUSION_WITH_TORCH
constexpr const char* kMethods = "geometric, opencv, dnn, fused";
#else
constexpr const char* kMethods = "geometric, opencv (built without LibTorch: no dnn, fused)";
#endif

std::vector<std::string> SplitMethods(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string m; std::getline(ss, m, ',');) {
    bool known = m == "geometric" || m == "opencv";
#ifdef UAFUSION_WITH_TORCH
    known |= m == "dnn" || m == "fused";
#endif
    if (!known)
      throw CommandError("unknown --method '" + m + "' (this build has: " + kMethods + ")");
    out.push_back(m);
  }
  if (out.empty()) throw CommandError("--method is empty");
  return out;
}

// `uafusion synth`'s metadata.jsonl, by resolved img0 path.
std::map<std::string, nlohmann::json> ReadMetadata(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CommandError("cannot read " + path + " (give --metadata)");
  std::map<std::string, nlohmann::json> out;
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.empty()) continue;
    try {
      const nlohmann::json j = nlohmann::json::parse(line);
      out[(dir / j.at("img0").get<std::string>()).lexically_normal().string()] = j;
    } catch (const std::exception& e) {
      throw CommandError(fmt::format("{}:{}: {}", path, line_no, e.what()));
    }
  }
  return out;
}

// The subset of one pair: its metadata fields joined by '/'. texture and plane are buckets.
std::string GroupOf(const nlohmann::json& meta, const std::vector<std::string>& keys) {
  std::string g;
  for (const std::string& k : keys) {
    std::string v;
    if (k == "texture")
      v = meta.value("textured_fraction", 1.0) < 0.5 ? "low-texture" : "textured";
    else if (k == "plane")
      v = meta.value("dominant_plane_fraction", 0.0) > 0.6 ? "near-planar" : "3d";
    else
      v = meta.value(k, std::string("?"));
    g += (g.empty() ? "" : "/") + v;
  }
  return g;
}

// "preset,motion;texture": groupings separated by ';', each crossing the keys its commas join.
std::vector<std::vector<std::string>> SplitGroupings(const std::string& s) {
  std::vector<std::vector<std::string>> out;
  std::stringstream groupings(s);
  for (std::string grouping; std::getline(groupings, grouping, ';');) {
    out.emplace_back();
    std::stringstream ss(grouping);
    for (std::string k; std::getline(ss, k, ',');) {
      if (k != "preset" && k != "motion" && k != "texture" && k != "plane")
        throw CommandError("unknown --group-by key '" + k + "' (preset, motion, texture, plane)");
      out.back().push_back(k);
    }
    if (out.back().empty()) throw CommandError("--group-by has an empty grouping: '" + s + "'");
  }
  return out;
}

void PrintSummary(const std::string& method, const ErrorSummary& s) {
  std::cout << fmt::format(
      "{:<10} {:>5} {:>5} {:>9.3f} {:>9.3f} {:>9.3f} {:>9.3f} {:>7.2f} {:>7.2f} {:>7.2f}\n", method,
      s.pairs, s.failures, s.rot_err_mean, s.rot_err_median, s.trans_err_mean, s.trans_err_median,
      s.auc5, s.auc10, s.auc20);
}

int Run(EvalArgs& a) {
  ResolvePipelineFlags(a.flags, &a.options);
  const std::vector<std::string> methods = SplitMethods(a.method);
  std::string err;
  if (a.pairs.empty() == a.dataset.empty())
    throw CommandError("give exactly one of --pairs and --dataset");
  const std::string source = a.pairs.empty() ? a.dataset : a.pairs;
  auto pairs = a.pairs.empty() ? ReadDataset(a.dataset, &err) : ReadPairsFile(a.pairs, &err);
  if (!pairs) throw CommandError(err);
  for (const PairRecord& p : *pairs)
    if (!p.has_intrinsics || !p.has_ground_truth)
      throw CommandError(
          fmt::format("{}:{}: eval needs K0, K1 and T_0to1 on every line", source, p.line));
  if (pairs->empty()) throw CommandError(source + ": no pairs");
  if (a.max_pairs > 0 && static_cast<int>(pairs->size()) > a.max_pairs) pairs->resize(a.max_pairs);
  std::vector<std::vector<std::string>> group_keys;
  std::map<std::string, nlohmann::json> metadata;
  if (!a.group_by.empty()) {
    group_keys = SplitGroupings(a.group_by);
    if (a.metadata.empty()) {
      if (a.pairs.empty()) throw CommandError("--group-by with --dataset needs --metadata");
      a.metadata = (std::filesystem::path(a.pairs).parent_path() / "metadata.jsonl").string();
    }
    metadata = ReadMetadata(a.metadata);
  }
  std::vector<GroupedResult> grouped;
  const bool want_net = std::count(methods.begin(), methods.end(), "dnn") +
                            std::count(methods.begin(), methods.end(), "fused") >
                        0;
#ifdef UAFUSION_WITH_TORCH
  std::optional<PoseNet> net;
  if (want_net) net = LoadNetworkOrThrow(a.model);
#endif

  std::ofstream out;
  if (!a.out.empty()) {
    out.open(a.out);
    if (!out) throw CommandError("cannot write " + a.out);
  }
  std::map<std::string, std::vector<PoseErrors>> errors;
  std::map<std::string, int> failures;
  ProgressBar bar(pairs->size(), "eval", !a.quiet);
  for (const PairRecord& p : *pairs) {
    std::map<std::string, nlohmann::json> lines;
    for (const auto& m : methods)
      lines[m] = {{"img0", p.image0}, {"img1", p.image1}, {"method", m}, {"line", p.line}};
    const RelativePose gt = GroundTruthPose(p);
    auto img0 = ReadPairImage(p, 0, &err);
    std::optional<cv::Mat> img1;
    if (img0) img1 = ReadPairImage(p, 1, &err);
    std::map<std::string, std::optional<RelativePose>> est;
    if (!img0 || !img1) {
      for (const auto& m : methods) lines[m].update({{"status", "image_error"}, {"message", err}});
    } else {
      const ImagePairResult r =
          SolveImagePair(*img0, *img1, p.camera0, p.camera1, a.options, nullptr, p.rot0, p.rot1);
      nlohmann::json net_fields;
      std::optional<RelativePose> pose_d, pose_f;
#ifdef UAFUSION_WITH_TORCH
      if (want_net) {
        const NetConfig& c = (*net)->config();
        const CachedPair cp =
            CachedPairFromSolution(p, p.line, *img0, *img1, r, c.image_width, c.image_height);
        const NetworkEstimate ne = EstimateWithNetwork(*net, cp);
        net_fields = NetworkEstimateToJson(r, ne);
        pose_d = PoseFromTheta(ne.theta_d);
        pose_f = PoseFromTheta(ne.theta_f);
        const PoseErrors eg =
            r.geometric.ok() ? ComputePoseErrors(r.geometric.pose, gt) : PoseErrors{};
        const PoseErrors ed = ComputePoseErrors(*pose_d, gt), ef = ComputePoseErrors(*pose_f, gt);
        net_fields["h_ratio"] = r.geometric.h_ratio;
        net_fields["configuration"] = ToString(r.geometric.configuration);
        net_fields["theta_gt"] = PoseVectorToJson(ThetaFromPose(gt));
        net_fields["err_R_g"] = JsonNumber(eg.rot_deg);
        net_fields["err_t_g"] = JsonNumber(eg.trans_deg);
        net_fields["err_R_d"] = JsonNumber(ed.rot_deg);
        net_fields["err_t_d"] = JsonNumber(ed.trans_deg);
        net_fields["err_R_f"] = JsonNumber(ef.rot_deg);
        net_fields["err_t_f"] = JsonNumber(ef.trans_deg);
      }
#endif
      for (const auto& m : methods) {
        nlohmann::json& j = lines[m];
        j["keypoints"] = {r.num_keypoints0, r.num_keypoints1};
        if (m == "dnn" || m == "fused") {
          j.update(net_fields);
          est[m] = m == "dnn" ? pose_d : pose_f;
        } else if (m == "geometric") {
          j.update(GeometricResultToJson(r.geometric));
          j["timings_ms"]["match"] = r.match_ms;
          j["time_ms"] = j["time_ms"].get<double>() + r.match_ms;
          if (r.geometric.ok()) est[m] = r.geometric.pose;
        } else {
          const auto t0 = std::chrono::steady_clock::now();
          const EssentialRansacResult cv = EstimateEssentialRansac(r.matches, r.camera0, r.camera1,
                                                                   OpenCvDefaultRansacOptions());
          const double ms =
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                  .count();
          j["status"] = cv.success ? "success" : "ransac_failed";
          if (!cv.success) j["message"] = cv.message;
          j["matches"] = r.matches.size();
          j["inliers"] = cv.num_inliers;
          j["time_ms"] = ms + r.match_ms;
          if (cv.success) {
            est[m] = cv.pose;
            j["theta"] = PoseVectorToJson(ThetaFromPose(cv.pose));
          }
        }
      }
    }
    std::string status;
    for (const auto& m : methods) {
      PoseErrors e;  // 180 / 180: a failure
      if (est[m])
        e = ComputePoseErrors(*est[m], gt);
      else
        ++failures[m];
      errors[m].push_back(e);
      if (!group_keys.empty()) {
        const auto it = metadata.find(std::filesystem::path(p.image0).lexically_normal().string());
        if (it == metadata.end())
          throw CommandError(
              fmt::format("{}:{}: {} is not in {}", source, p.line, p.image0, a.metadata));
        std::vector<std::string> groups;
        for (const auto& keys : group_keys) groups.push_back(GroupOf(it->second, keys));
        grouped.push_back({groups, m, e, !est[m], lines[m].value("inliers", 0)});
      }
      lines[m]["err_R"] = JsonNumber(e.rot_deg);
      lines[m]["err_t"] = JsonNumber(e.trans_deg);
      if (out) out << lines[m].dump() << "\n";
      if (status.empty()) status = fmt::format("err_R {:.2f} err_t {:.2f}", e.rot_deg, e.trans_deg);
    }
    out.flush();
    bar.Advance(status);
  }
  bar.Finish();

  std::cout << fmt::format("{}: {} pairs\n", source, pairs->size());
  std::cout << fmt::format("{:<10} {:>5} {:>5} {:>9} {:>9} {:>9} {:>9} {:>7} {:>7} {:>7}\n",
                           "method", "pairs", "fail", "R_mean", "R_median", "t_mean", "t_median",
                           "AUC@5", "AUC@10", "AUC@20");
  nlohmann::json summary;
  for (const auto& m : methods) {
    const ErrorSummary s = SummarizeErrors(errors[m], failures[m]);
    PrintSummary(m, s);
    summary["methods"][m] = ErrorSummaryToJson(s);
  }
  std::cout
      << "errors in degrees; t error is min(e, 180 - e); AUC in percent of max(err_R, err_t)\n";
  if (!group_keys.empty()) {
    const std::vector<GroupSummary> rows = SummarizeGroups(grouped);
    std::cout << "\nby " << a.group_by << ":\n" << GroupTableMarkdown(rows);
    auto write = [](const std::string& path, const std::string& text) {
      if (path.empty()) return;
      std::ofstream f(path);
      if (!f) throw CommandError("cannot write " + path);
      f << text;
    };
    write(a.report_md, GroupTableMarkdown(rows));
    write(a.report_csv, GroupTableCsv(rows));
  }
  if (!a.summary.empty()) {
    // The first method's keys at the top level, every method under "methods".
    nlohmann::json top = summary["methods"][methods.front()];
    top["method"] = methods.front();
    top["source"] = source;
    top["methods"] = summary["methods"];
    std::ofstream s(a.summary);
    if (!s) throw CommandError("cannot write " + a.summary);
    s << top.dump(2) << "\n";
  }
  return 0;
}

}  // namespace

void AddEvalCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* sub =
      app.add_subcommand("eval", "Evaluate on a SuperGlue-format pairs file with ground truth");
  sub->add_option("--pairs", args->pairs, "img0 img1 rot0 rot1 K0[9] K1[9] T_0to1[16] per line");
  sub->add_option("--dataset", args->dataset,
                  "tum:DIR | kitti:SEQDIR | colmap:MODELDIR | pairs:FILE | demon-h5:FILE | "
                  "scannet-banet:LIST,root=DIR, options after commas "
                  "(see io/dataset_readers.h)");
  sub->add_option(
         "--method", args->method,
         "Comma-separated: geometric, opencv (plain findEssentialMat + recoverPose), dnn (the "
         "network alone), fused (network + geometry)")
      ->capture_default_str();
  sub->add_option("--model", args->model,
                  "Model for --method dnn,fused (default: " + DefaultModelPath() + ")");
  sub->add_option("--out", args->out, "Write one JSON line per pair and method");
  sub->add_option("--summary", args->summary, "Write the summary as JSON");
  sub->add_option("--max-pairs", args->max_pairs, "Evaluate at most this many pairs (0: all)");
  sub->add_option("--group-by", args->group_by,
                  "Also report per subset of preset, motion, texture, plane (from uafusion "
                  "synth's metadata.jsonl): ',' crosses keys, ';' adds another grouping");
  sub->add_option("--metadata", args->metadata,
                  "metadata.jsonl for --group-by (default: beside the pairs file)");
  sub->add_option("--report-md", args->report_md, "Write the per-subset table as Markdown");
  sub->add_option("--report-csv", args->report_csv, "Write the per-subset table as CSV");
  sub->add_flag("--quiet", args->quiet, "No progress bar");
  AddPipelineFlags(sub, &args->options, &args->flags);
  sub->callback([args, exit_code] { *exit_code = Run(*args); });
}

}  // namespace uafusion::cli
