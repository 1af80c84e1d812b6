// uafusion calibrate (--pairs FILE | --dataset SPEC) [--model M.pt] --out M_calibrated.pt
//                    [--fit-share 0.5] [--seed S] [--max-pairs N] [--branches LIST]
//                    [--label-spread] [--network-per-regime]
// Honest sigma for a new camera or domain without retraining: runs the geometric solver and the
// network on a user's labelled pairs, fits per-parameter scales of sigma for the geometric, the
// network and the fused estimate on one split (train/sigma_calibration_fit.h), reports coverage
// before and after on the other split, and writes the model with the calibration inside (the
// source, the split and the report travel with it). `pose` and `eval` then use it and say so.
#include <fmt/format.h>

#include <iostream>
#include <sstream>

#include "commands.h"
#include "labelled_pairs.h"
#include "network_flags.h"
#include "pipeline_flags.h"
#include "progress_bar.h"
#include "uafusion/io/calibration_geometry.h"
#include "uafusion/io/dataset_readers.h"
#include "uafusion/io/pair_images.h"
#include "uafusion/io/pairs_file.h"
#include "uafusion/net/model_io.h"
#include "uafusion/pipeline/network_input.h"
#include "uafusion/train/inference.h"
#include "uafusion/train/sigma_calibration_fit.h"

namespace uafusion::cli {

namespace {

struct CalibrateArgs {
  std::string pairs, dataset, model, out;
  CalibrationOptions calibration;
  GateFlags gate;
  int max_pairs = 0;
  std::string branches = "geometric,dnn,fused";
  bool quiet = false;
  ImagePairOptions options;
  PipelineFlags flags;
};

// One labelled pair through the solver and the network alone (raw sigma); nullopt when an image
// does not read (counted, not fatal: calibration needs many pairs, not every one).
std::optional<CalibrationSample> Sample(PoseNet& net, const PairRecord& p,
                                        const ImagePairOptions& options) {
  std::string err;
  const auto img0 = ReadPairImage(p, 0, &err);
  const auto img1 = img0 ? ReadPairImage(p, 1, &err) : std::nullopt;
  if (!img0 || !img1) return std::nullopt;
  const ImagePairResult r =
      SolveImagePair(*img0, *img1, p.camera0, p.camera1, options, nullptr, p.rot0, p.rot1);
  const NetConfig& c = net->config();
  const NetworkInput input = MakeNetworkInput(r, *img0, *img1, p.camera0, p.camera1, p.rot0, p.rot1,
                                              {c.image_width, c.image_height});
  const RawNetworkPose e = RunNetworkAlone(net, input);
  CalibrationSample s;
  s.theta_gt = ThetaFromPose(GroundTruthPose(p));
  s.geometry_ok = input.geometry_ok();
  s.theta_g = input.theta_g;
  s.lambda_g = input.lambda_g;
  s.sigma_scale = input.sigma_scale;
  s.theta_d = e.theta_d;
  s.lambda_d = e.lambda_d;
  return s;
}

// One line per branch: its scales and the held-out coverage under report[before] and
// report[after]; with without_geometry, the network's and the fused lines of the held-out pairs
// where geometry gave no pose (where both are the network's, under its scale there).
void PrintCoverage(const SigmaCalibration& c, const std::string& before, const std::string& after,
                   bool without_geometry = false) {
  using Branches = std::vector<std::pair<std::string, const PoseVector*>>;
  const PoseVector& network = c.NetworkScale(!without_geometry);
  const Branches branches = without_geometry ? Branches{{"dnn", &network}, {"fused", &network}}
                                             : Branches{{"geometric", &c.geometric_scale},
                                                        {"dnn", &network},
                                                        {"fused", &c.fused_scale}};
  auto pct = [](const nlohmann::json& v) {
    return v.is_number() ? fmt::format("{:.0f}", 100 * v.get<double>()) : std::string("-");
  };
  for (const auto& [name, scale] : branches) {
    std::cout << fmt::format("  {:<9}", name);
    for (int p = 0; p < kNumPoseParams; ++p) {
      const auto& b = c.report[before][name][kPoseParamNames[p]];
      const auto& a = c.report[after][name][kPoseParamNames[p]];
      std::cout << fmt::format("  {} x{:.2f} {}/{}->{}/{}%", kPoseParamNames[p], (*scale)[p],
                               pct(b["within_1_sigma"]), pct(b["within_2_sigma"]),
                               pct(a["within_1_sigma"]), pct(a["within_2_sigma"]));
    }
    std::cout << "\n";
  }
}

void PrintReport(const SigmaCalibration& c) {
  std::cout << fmt::format(
      "sigma calibration from {} pairs of {} ({} held out); held-out share within 1 / 2 sigma "
      "(a Gaussian: 68% / 95%), before -> after:\n",
      c.fit_pairs, c.source, c.report["held_out_pairs"].get<int>());
  PrintCoverage(c, "before", "after");
  const int failed = c.report.value("held_out_pairs_without_geometry", 0);
  if (failed > 0 && c.report.contains("after_without_geometry")) {
    std::cout << fmt::format("of them the {} pairs where geometry gave no pose{}:\n", failed,
                             c.network_scale_without_geometry
                                 ? " (the network's scale fitted apart, --network-per-regime)"
                                 : "");
    PrintCoverage(c, "before_without_geometry", "after_without_geometry", true);
  }
  if (!c.report.contains("label_sigma_deg")) return;
  std::cout << "labels' own spread (fitted beside the scales, not stored):";
  for (int p = 0; p < kNumPoseParams; ++p)
    std::cout << fmt::format(" {} {:.3g} deg", kPoseParamNames[p],
                             c.report["label_sigma_deg"][p].get<double>());
  std::cout << "\nthe same against the truth (each error's sigma widened by that spread):\n";
  PrintCoverage(c, "before_labels_removed", "after_labels_removed");
}

// --branches: a comma list of geometric, dnn and fused, the scales to fit (the others stay 1).
void ParseBranches(const std::string& list, CalibrationOptions* o) {
  o->fit_geometric = o->fit_network = o->fit_fused = false;
  std::stringstream in(list);
  for (std::string b; std::getline(in, b, ',');) {
    if (b == "geometric")
      o->fit_geometric = true;
    else if (b == "dnn")
      o->fit_network = true;
    else if (b == "fused")
      o->fit_fused = true;
    else
      throw CommandError("calibrate: --branches takes geometric, dnn and fused, not '" + b + "'");
  }
  if (!o->fit_geometric && !o->fit_network && !o->fit_fused)
    throw CommandError("calibrate: --branches names no branch");
}

int Run(CalibrateArgs& a) {
  ParseBranches(a.branches, &a.calibration);
  if (a.calibration.network_per_regime && !a.calibration.fit_network)
    throw CommandError(
        "calibrate: --network-per-regime fits the network's scale; keep dnn in "
        "--branches");
  if (a.calibration.label_spread && !a.calibration.fit_geometric)
    throw CommandError(
        "calibrate: --label-spread is fitted beside the geometric scale; keep geometric in "
        "--branches");
  a.calibration.Check();  // before the pairs are run, not after
  ResolvePipelineFlags(a.flags, &a.options);
  const std::vector<PairRecord> pairs =
      ReadLabelledPairs(a.pairs, a.dataset, a.max_pairs, "calibrate");
  const std::string source = a.pairs.empty() ? a.dataset : a.pairs;
  PoseNet net = LoadNetworkOrThrow(a.model, a.gate);
  // The fused scale is fitted on the gated fusion, with the solver's own minimum: one theta_g
  // serves the geometric and the fused branch.
  a.calibration.gate = net->config().gate;
  a.calibration.gate.choose_minimum = false;
  a.calibration.gate.own_minimum_sigma = false;
  if (net->config().uncertainty == UncertaintyMode::kNone)
    throw CommandError("calibrate: this model predicts no uncertainty (uncertainty=none)");
  if (net->calibration())
    std::cerr << "calibrate: refitting; the model's calibration is replaced\n";
  std::vector<CalibrationSample> samples;
  int image_errors = 0;
  ProgressBar bar(pairs.size(), "calibrate", !a.quiet);
  for (const PairRecord& p : pairs) {
    if (auto s = Sample(net, p, a.options))
      samples.push_back(*s);
    else
      ++image_errors;
    bar.Advance();
  }
  bar.Finish();
  if (image_errors > 0)
    std::cerr << "calibrate: " << image_errors << " pairs had unreadable images\n";
  std::string err;
  std::optional<SigmaCalibration> c = FitSigmaCalibration(samples, a.calibration, source, &err);
  if (!c) throw CommandError(err);
  RecordCalibrationGeometry(a.options.geometric, &*c);  // what its geometric scales are ratios to
  net->set_calibration(*c);
  if (!SaveModel(net, a.out, &err)) throw CommandError(err);
  PrintReport(*c);
  std::cout << "wrote " << a.out << "\n";
  NoteSigmaCorrection(a.flags,
                      a.options.geometric);  // the geometric scales were fitted on that sigma
  return 0;
}

}  // namespace

void AddCalibrateCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* sub = app.add_subcommand(
      "calibrate", "Fit per-parameter sigma scales on labelled pairs and store them in the model");
  sub->add_option("--pairs", args->pairs, "img0 img1 rot0 rot1 K0[9] K1[9] T_0to1[16] per line");
  sub->add_option("--dataset", args->dataset, "A dataset spec, as in eval --dataset");
  sub->add_option("--model", args->model,
                  "Model to calibrate (default: " + DefaultModelPath() + ")");
  sub->add_option("--out", args->out, "The calibrated model file")->required();
  sub->add_option("--fit-share", args->calibration.fit_share,
                  "Share of the pairs fitted on; the rest reports coverage")
      ->capture_default_str();
  sub->add_option("--seed", args->calibration.seed, "Which pairs are held out")
      ->capture_default_str();
  sub->add_option("--max-pairs", args->max_pairs, "Use at most this many pairs (0: all)");
  sub->add_option("--branches", args->branches,
                  "The scales to fit, a comma list of geometric, dnn and fused (the others stay 1)")
      ->capture_default_str();
  sub->add_flag("--reweight", args->calibration.reweight,
                "Let the geometric and network scales change the fusion weights too (default: "
                "only the reported sigma change; reweight only on data like your own)");
  sub->add_flag("--label-spread", args->calibration.label_spread,
                "The labels carry an error of their own (a depth camera's or a reconstruction's "
                "poses): fit a constant spread of theirs beside the scales and keep it out of the "
                "stored sigma");
  sub->add_flag("--network-per-regime", args->calibration.network_per_regime,
                "Fit the network's scale apart on the pairs where geometry gave no pose (the "
                "network is on its own there; needs enough such pairs in the fitting split)");
  sub->add_flag("--quiet", args->quiet, "No progress bar");
  AddGateFlags(sub, &args->gate);
  AddPipelineFlags(sub, &args->options, &args->flags);
  sub->callback([args, exit_code] { *exit_code = Run(*args); });
}

}  // namespace uafusion::cli
