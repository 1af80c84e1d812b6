// uafusion eval (--pairs FILE | --dataset SPEC) [--method geometric,opencv,dnn,fused]
//               [--out results.jsonl] [--summary s.json]
//               [--group-by KEYS [--metadata M] [--report-md T.md] [--report-csv T.csv]]
// Reads and solves each pair with ground truth once (SIFT and the geometric pipeline, and the
// network when a method needs it), scores every --method on it through the table of evaluators
// below, writes one JSON line per pair and method (io/result_json.h), and prints the errors per
// method and, with --group-by, per subset of `uafusion synth`'s metadata.
#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "labelled_pairs.h"
#include "network_flags.h"
#include "pipeline_flags.h"
#include "progress_bar.h"
#include "uafusion/eval/grouped_summary.h"
#include "uafusion/eval/pose_metrics.h"
#include "uafusion/features/image_loading.h"
#include "uafusion/io/dataset_readers.h"
#include "uafusion/io/pair_images.h"
#include "uafusion/io/pairs_file.h"
#include "uafusion/io/result_json.h"
#include "uafusion/pipeline/network_input.h"
#include "uafusion/util/atomic_file.h"
#include "uafusion/util/timer.h"

namespace uafusion::cli {

namespace {

struct EvalArgs {
  std::string pairs, dataset, method = "geometric", out, summary;
  std::string group_by, metadata, report_md, report_csv, model;
  int max_pairs = 0;
  bool quiet = false;
  ImagePairOptions options;
  PipelineFlags flags;
  GateFlags gate;
};

#ifdef UAFUSION_WITH_TORCH
constexpr bool kHasNetwork = true;
constexpr const char* kMethods = "geometric, opencv, dnn, fused";
#else
constexpr bool kHasNetwork = false;
constexpr const char* kMethods = "geometric, opencv (built without LibTorch: no dnn, fused)";
#endif

// What every method sees of one pair: the pair is read, matched and solved once for all of them.
struct PairContext {
  const RelativePose& ground_truth;
  const ImagePairResult& solved;   // SIFT and the geometric pipeline
  const NetworkEstimate* network;  // when a method of this run needs the network, else null
};

// One method's result on one pair.
struct MethodResult {
  nlohmann::json record;             // its fields of the JSONL line (io/result_json.h)
  std::optional<RelativePose> pose;  // none: a failure, counted as error 180/180
  int inliers = 0;                   // for the per-subset table
};

MethodResult EvaluateGeometric(const PairContext& c) {
  const GeometricPoseResult& g = c.solved.geometric;
  MethodResult m{GeometricRecordToJson(c.solved), std::nullopt, g.num_inliers};
  if (g.ok()) m.pose = g.pose;
  return m;
}

// OpenCV's findEssentialMat + recoverPose with its defaults on the same matches: the baseline
// that shows what the refinement and the re-selection add; its 1 px scaled as the solver's is.
MethodResult EvaluateOpenCv(const PairContext& c) {
  const ImagePairResult& r = c.solved;
  EssentialRansacOptions options = OpenCvDefaultRansacOptions();
  options.threshold_px *= r.threshold_scale;
  const Timer timer;
  const EssentialRansacResult cv =
      EstimateEssentialRansac(r.matches, r.camera0, r.camera1, options);
  const double ms = timer.ElapsedMs();
  MethodResult m{OpenCvRecordToJson(r, cv, ms), std::nullopt, cv.num_inliers};
  if (cv.success) m.pose = cv.pose;
  return m;
}

// dnn and fused write the same record, with the errors of all three estimates (analyze reads
// them); they differ in the pose they are scored by.
MethodResult EvaluateNetwork(const PairContext& c, bool fused) {
  const GeometricPoseResult& g = c.solved.geometric;
  const NetworkEstimate& e = *c.network;
  const RelativePose pose_d = PoseFromTheta(e.theta_d), pose_f = PoseFromTheta(e.theta_f);
  NetworkErrors errors;
  errors.theta_gt = ThetaFromPose(c.ground_truth);
  if (g.ok()) errors.geometric = ComputePoseErrors(g.pose, c.ground_truth);
  errors.network = ComputePoseErrors(pose_d, c.ground_truth);
  errors.fused = ComputePoseErrors(pose_f, c.ground_truth);
  return {NetworkEvalRecordToJson(c.solved, e, errors), fused ? pose_f : pose_d, g.num_inliers};
}
MethodResult EvaluateDnn(const PairContext& c) { return EvaluateNetwork(c, false); }
MethodResult EvaluateFused(const PairContext& c) { return EvaluateNetwork(c, true); }

// The methods eval can run, by --method name.
struct Evaluator {
  const char* name;
  bool needs_network;  // reads the pair's NetworkEstimate (LibTorch builds only)
  MethodResult (*evaluate)(const PairContext&);
};
constexpr Evaluator kEvaluators[] = {{"geometric", false, EvaluateGeometric},
                                     {"opencv", false, EvaluateOpenCv},
                                     {"dnn", true, EvaluateDnn},
                                     {"fused", true, EvaluateFused}};

// --method's comma-separated names, looked up once, in their order.
std::vector<const Evaluator*> FindEvaluators(const std::string& names) {
  std::vector<const Evaluator*> out;
  std::stringstream ss(names);
  for (std::string m; std::getline(ss, m, ',');) {
    const Evaluator* e = std::find_if(std::begin(kEvaluators), std::end(kEvaluators),
                                      [&](const Evaluator& x) { return m == x.name; });
    if (e == std::end(kEvaluators) || (e->needs_network && !kHasNetwork))
      throw CommandError("unknown --method '" + m + "' (this build has: " + kMethods + ")");
    out.push_back(e);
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

// --group-by: its groupings and the metadata they read.
struct Grouping {
  std::vector<std::vector<std::string>> keys;      // one list per grouping; empty: no --group-by
  std::string metadata_path;                       // --metadata, or beside the pairs file
  std::map<std::string, nlohmann::json> metadata;  // by resolved img0 path
};

Grouping ReadGrouping(const EvalArgs& a) {
  Grouping g;
  if (a.group_by.empty()) return g;
  g.keys = SplitGroupings(a.group_by);
  g.metadata_path = a.metadata;
  if (g.metadata_path.empty()) {
    if (a.pairs.empty()) throw CommandError("--group-by with --dataset needs --metadata");
    g.metadata_path = (std::filesystem::path(a.pairs).parent_path() / "metadata.jsonl").string();
  }
  g.metadata = ReadMetadata(g.metadata_path);
  return g;
}

// The subsets a pair counts in, one per grouping.
std::vector<std::string> GroupsOf(const Grouping& g, const PairRecord& p,
                                  const std::string& source) {
  const auto it = g.metadata.find(std::filesystem::path(p.image0).lexically_normal().string());
  if (it == g.metadata.end())
    throw CommandError(
        fmt::format("{}:{}: {} is not in {}", source, p.line, p.image0, g.metadata_path));
  std::vector<std::string> groups;
  for (const auto& keys : g.keys) groups.push_back(GroupOf(it->second, keys));
  return groups;
}

// What Run reads and loads once, before the first pair.
struct EvalSetup {
  std::vector<const Evaluator*> methods;  // in --method order
  std::string source;                     // --pairs or --dataset, for messages
  std::vector<PairRecord> pairs;
  Grouping grouping;
  std::string sigma_correction;  // the geometric sigma correction in use (Name(); empty: none)
#ifdef UAFUSION_WITH_TORCH
  std::optional<PoseNet> net;  // when a method needs it
#endif
};

EvalSetup Setup(EvalArgs& a) {
  ResolvePipelineFlags(a.flags, &a.options);
  EvalSetup s;
  s.sigma_correction = a.options.geometric.sigma_correction.Name();
  s.methods = FindEvaluators(a.method);
  s.pairs = ReadLabelledPairs(a.pairs, a.dataset, a.max_pairs, "eval");
  s.source = a.pairs.empty() ? a.dataset : a.pairs;
  s.grouping = ReadGrouping(a);
#ifdef UAFUSION_WITH_TORCH
  if (std::any_of(s.methods.begin(), s.methods.end(),
                  [](const Evaluator* m) { return m->needs_network; }))
    s.net = LoadNetworkOrThrow(a.model, a.gate);
  if (s.net && (*s.net)->calibration())
    std::cerr << "eval: the model's sigma is calibrated (uafusion calibrate on "
              << (*s.net)->calibration()->fit_pairs << " pairs of "
              << (*s.net)->calibration()->source << ")\n";
  if (s.net) NoteCalibrationGeometry((*s.net)->calibration(), a.options.geometric);
#endif
  return s;
}

#ifdef UAFUSION_WITH_TORCH
NetworkEstimate EstimateNetwork(PoseNet& net, const PairRecord& p, const cv::Mat& image0,
                                const cv::Mat& image1, const ImagePairResult& r) {
  const NetConfig& c = net->config();
  const NetworkInput input = MakeNetworkInput(r, image0, image1, p.camera0, p.camera1, p.rot0,
                                              p.rot1, {c.image_width, c.image_height});
  return EstimateWithNetwork(net, input);
}
#endif

// One method's outcome on one pair: its JSONL line and what the summaries count.
struct MethodOutcome {
  std::string method;
  nlohmann::json line;
  PoseErrors errors;  // 180/180: a failure
  bool failed = true;
  int inliers = 0;
};

MethodOutcome Score(const PairRecord& p, const std::string& method, const ImagePairResult* solved,
                    MethodResult result, const RelativePose& ground_truth) {
  MethodOutcome o;
  o.method = method;
  o.failed = !result.pose;
  o.inliers = result.inliers;
  if (result.pose) o.errors = ComputePoseErrors(*result.pose, ground_truth);
  o.line = EvalLineToJson(p, method, solved, std::move(result.record), o.errors);
  return o;
}

// Every method of the run on one pair, in --method order. An unreadable image fails them all.
std::vector<MethodOutcome> SolveAndScorePair(EvalSetup& s, const PairRecord& p,
                                             const ImagePairOptions& options) {
  const RelativePose gt = GroundTruthPose(p);
  std::string err;
  auto img0 = ReadPairImage(p, 0, &err);
  std::optional<cv::Mat> img1;
  if (img0) img1 = ReadPairImage(p, 1, &err);
  std::vector<MethodOutcome> out;
  if (!img0 || !img1) {
    for (const Evaluator* m : s.methods)
      out.push_back(Score(p, m->name, nullptr, {ImageErrorRecordToJson(err), std::nullopt, 0}, gt));
    return out;
  }
  const ImagePairResult r =
      SolveImagePair(*img0, *img1, p.camera0, p.camera1, options, nullptr, p.rot0, p.rot1);
  std::optional<NetworkEstimate> network;
#ifdef UAFUSION_WITH_TORCH
  if (s.net) network = EstimateNetwork(*s.net, p, *img0, *img1, r);
#endif
  const PairContext c{gt, r, network ? &*network : nullptr};
  for (const Evaluator* m : s.methods) out.push_back(Score(p, m->name, &r, m->evaluate(c), gt));
  return out;
}

// SolveAndScorePair, where anything that goes wrong on this pair (a file name the filesystem
// refuses, a solver exception) fails this pair's methods and not the run.
std::vector<MethodOutcome> EvaluatePair(EvalSetup& s, const PairRecord& p,
                                        const ImagePairOptions& options) {
  try {
    return SolveAndScorePair(s, p, options);
  } catch (const std::exception& e) {
    std::vector<MethodOutcome> out;
    for (const Evaluator* m : s.methods)
      out.push_back(
          Score(p, m->name, nullptr,
                {PairErrorRecordToJson(std::string("pair failed: ") + e.what()), std::nullopt, 0},
                GroundTruthPose(p)));
    return out;
  }
}

// Per method name: every pair's errors and the failures; per pair and method, its subsets.
struct EvalTally {
  std::map<std::string, std::vector<PoseErrors>> errors;
  std::map<std::string, int> failures;
  std::vector<GroupedResult> grouped;  // with --group-by
};

// Counts one pair's outcomes and writes their lines; returns the progress bar's status.
std::string Record(const EvalSetup& s, const PairRecord& p,
                   const std::vector<MethodOutcome>& outcomes, EvalTally& t, std::ofstream& out) {
  const bool grouped = !s.grouping.keys.empty();
  const std::vector<std::string> groups =
      grouped ? GroupsOf(s.grouping, p, s.source) : std::vector<std::string>{};
  for (const MethodOutcome& o : outcomes) {
    t.errors[o.method].push_back(o.errors);
    if (o.failed) ++t.failures[o.method];
    if (grouped) t.grouped.push_back({groups, o.method, o.errors, o.failed, o.inliers});
    if (out.is_open()) out << o.line.dump() << "\n";
  }
  if (out.is_open()) {
    out.flush();  // a line a pair, so that a killed run keeps what it did
    if (!out)
      throw CommandError("cannot write the --out JSONL (" + std::string(std::strerror(errno)) +
                         ")");
  }
  const PoseErrors& first = outcomes.front().errors;
  return fmt::format("err_R {:.2f} err_t {:.2f}", first.rot_deg, first.trans_deg);
}

std::ofstream OpenOutput(const std::string& path) {
  std::ofstream out;
  if (path.empty()) return out;
  out.open(path);
  if (!out) throw CommandError(path + ": cannot write (" + std::string(std::strerror(errno)) + ")");
  return out;
}

EvalTally EvaluateAll(EvalSetup& s, const EvalArgs& a, std::ofstream& out) {
  EvalTally t;
  ProgressBar bar(s.pairs.size(), "eval", !a.quiet);
  for (const PairRecord& p : s.pairs)
    bar.Advance(Record(s, p, EvaluatePair(s, p, a.options), t, out));
  bar.Finish();
  return t;
}

using MethodSummaries = std::vector<std::pair<std::string, ErrorSummary>>;

// Per method, in --method order, over every pair.
MethodSummaries Summarize(const EvalSetup& s, EvalTally& t) {
  MethodSummaries out;
  for (const Evaluator* m : s.methods)
    out.emplace_back(m->name, SummarizeErrors(t.errors[m->name], t.failures[m->name]));
  return out;
}

void PrintSummaries(const EvalSetup& s, const MethodSummaries& summaries) {
  std::cout << fmt::format("{}: {} pairs\n", s.source, s.pairs.size());
  std::cout << fmt::format("{:<10} {:>5} {:>5} {:>9} {:>9} {:>9} {:>9} {:>7} {:>7} {:>7}\n",
                           "method", "pairs", "fail", "R_mean", "R_median", "t_mean", "t_median",
                           "AUC@5", "AUC@10", "AUC@20");
  for (const auto& [method, summary] : summaries) PrintSummary(method, summary);
  std::cout
      << "errors in degrees; t error is min(e, 180 - e); AUC in percent of max(err_R, err_t)\n";
  std::cout << (s.sigma_correction.empty()
                    ? std::string("geometric sigma: first order (no sigma correction)\n")
                    : "geometric sigma corrected by " + s.sigma_correction +
                          " (uafusion fit-sigma; the plane model's sigma is its own)\n");
}

// Writes `text` to `path` whole or not at all (util/atomic_file.h), unless the path is empty (the
// option was not given).
void WriteText(const std::string& path, const std::string& text) {
  if (path.empty()) return;
  std::string error;
  if (!WriteStringAtomically(path, "the report", text, &error)) throw CommandError(error);
}

// --group-by: the per-subset table, printed and written as --report-md and --report-csv.
void ReportGroups(const EvalArgs& a, const EvalSetup& s, const EvalTally& t) {
  if (s.grouping.keys.empty()) return;
  const std::vector<GroupSummary> rows = SummarizeGroups(t.grouped);
  std::cout << "\nby " << a.group_by << ":\n" << GroupTableMarkdown(rows);
  WriteText(a.report_md, GroupTableMarkdown(rows));
  WriteText(a.report_csv, GroupTableCsv(rows));
}

int Run(EvalArgs& a) {
  EvalSetup s = Setup(a);
  std::ofstream out = OpenOutput(a.out);
  EvalTally tally = EvaluateAll(s, a, out);
  const MethodSummaries summaries = Summarize(s, tally);
  PrintSummaries(s, summaries);
  ReportGroups(a, s, tally);
  if (!a.summary.empty())
    WriteText(a.summary, EvalSummaryToJson(s.source, summaries).dump(2) + "\n");
  NoteSigmaCorrection(a.flags, a.options.geometric);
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
  AddGateFlags(sub, &args->gate);
  AddMinimumFlag(sub, &args->gate);
  AddPipelineFlags(sub, &args->options, &args->flags);
  sub->callback([args, exit_code] { *exit_code = Run(*args); });
}

}  // namespace uafusion::cli
