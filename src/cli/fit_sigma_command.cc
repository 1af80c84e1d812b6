// uafusion fit-sigma --out models/geometric_sigma.json [--count N] [--seed S] [--holdout F]: fits
// the geometric sigma correction (pipeline/sigma_correction.h) by maximum likelihood on seeded
// generated problems, and prints how honest sigma is before and after on the held-out ones.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <fstream>
#include <iostream>
#include <optional>

#include "commands.h"
#include "pipeline_flags.h"
#include "progress_bar.h"
#include "uafusion/data/sigma_fit_problems.h"
#include "uafusion/io/sigma_correction_file.h"

namespace uafusion::cli {

namespace {

struct FitSigmaArgs {
  std::string out, dump;
  std::string weights_from;  // a correction whose weights are kept (only the floor is fitted)
  // Left out of the fit (their weights stay 0): the first-order sigma already carries both, and
  // without them the correction is a factor on it that the configuration predicts. The held-out
  // coverage of generated problems is the same with and without them, and the point-noise
  // benchmark's forward and sideways NEES stay calibrated only without them.
  std::vector<std::string> exclude = {"log_sigma", "log_residual_sigma"};
  double holdout = 0.25;
  double translation_floor = -1.0;  // the direction's floor c (< 0: fitted; 0: none)
  bool quiet = false;
  SigmaFitProblemOptions problems;
  SigmaFitOptions fit;
  ImagePairOptions pipeline;  // only its geometric part is used
  PipelineFlags flags;
};

void PrintGroup(const std::string& name, const nlohmann::json& before,
                const nlohmann::json& after) {
  std::string line = fmt::format(
      "{:<13} {:>5}  NEES mean {:>9.2f} -> {:>7.2f}, median {:>8.2f} -> "
      "{:>6.2f}; within 1 sigma",
      name, before["problems"].get<int>(), before["nees_mean"].get<double>(),
      after["nees_mean"].get<double>(), before["nees_median"].get<double>(),
      after["nees_median"].get<double>());
  for (int k = 0; k < kNumPoseParams; ++k)
    line += fmt::format(" {:.0f}->{:.0f}%", 100 * before["parameters"][k]["within_1"].get<double>(),
                        100 * after["parameters"][k]["within_1"].get<double>());
  std::cout << line << "\n";
}

// The indices of the named features; throws CommandError on an unknown name.
std::vector<int> FeatureIndices(const std::vector<std::string>& names) {
  const std::vector<std::string>& all = SigmaFeatureNames();
  std::vector<int> out;
  for (const std::string& n : names) {
    if (n.empty() || n == "none") continue;  // --exclude none: every feature
    const auto it = std::find(all.begin(), all.end(), n);
    if (it == all.end() || it == all.begin())
      throw CommandError("--exclude: '" + n + "' is not a feature that can be left out");
    out.push_back(static_cast<int>(it - all.begin()));
  }
  return out;
}

nlohmann::json ReportJson(const SigmaFitReport& r) {
  return {{"samples", r.samples},
          {"iterations", r.iterations},
          {"converged", r.converged},
          {"nll_before", r.nll_before},
          {"nll_after", r.nll_after}};
}

// The correction of --weights-from, checked against this run's sigma and RANSAC before any
// problem is solved.
SigmaCorrection LoadKeptWeights(const FitSigmaArgs& a) {
  std::string err;
  const std::optional<SigmaCorrection> given = LoadSigmaCorrection(a.weights_from, &err);
  if (!given) throw CommandError(err);
  const GeometricPoseOptions& o = a.pipeline.geometric;
  if (const std::string why =
          SigmaCorrectionSigmaMismatch(*given, !o.uncertainty.scale_by_residual_variance);
      !why.empty())
    throw CommandError("--weights-from: " + a.weights_from + " was " + why);
  // Refused, not noted as elsewhere: the new file would carry another RANSAC's weights.
  if (!SigmaCorrectionRansacMismatch(*given, o.ransac.method).empty())
    throw CommandError("--weights-from: " + a.weights_from + " was fitted on " + given->ransac +
                       "'s poses; give --ransac " + given->ransac);
  return *given;
}

// The weights of `given` (--weights-from), with the report of their own fit (which the new file
// would otherwise lose; an earlier floor-only file's is carried through, not nested), and their
// source. A file that does not say which RANSAC it was fitted on leaves the new one not saying
// either: its weights may be another RANSAC's.
std::string KeepWeights(const FitSigmaArgs& a, const SigmaCorrection& given, SigmaCorrection* c,
                        nlohmann::json* fit_report) {
  c->weights = given.weights;
  c->max_log_scale = given.max_log_scale;
  c->max_translation_floor = given.max_translation_floor;
  c->ransac = given.ransac;
  const std::string source = given.source.substr(0, given.source.find("; translation floor"));
  nlohmann::json& from = (*fit_report)["weights_from"];
  from = {{"file", a.weights_from}, {"source", source}};
  std::ifstream in(a.weights_from);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_object() && j.contains("report") && j["report"].contains("fit")) {
    const nlohmann::json& f = j["report"]["fit"];
    from["fit"] = f.contains("weights_from") && f["weights_from"].contains("fit")
                      ? f["weights_from"]["fit"]
                      : f;
  }
  return source;
}

// Fit split: the first (1 - holdout) of the problems; the rest are only measured. An excluded
// feature is zero in every sample, so the ridge keeps its weight at exactly 0. With `kept`
// (--weights-from) its weights stay and only the floor is fitted. Returns the correction and sets
// its source.
SigmaCorrection Fit(const std::vector<SigmaFitProblem>& fit, const std::string& problems,
                    const FitSigmaArgs& a, const std::optional<SigmaCorrection>& kept,
                    nlohmann::json* fit_report) {
  SigmaCorrection c;
  c.scale_by_residual_variance = a.pipeline.geometric.uncertainty.scale_by_residual_variance;
  c.ransac = ToString(a.pipeline.geometric.ransac.method);
  if (kept) {
    c.source = KeepWeights(a, *kept, &c, fit_report) + "; translation floor: " + problems;
  } else {
    const std::vector<int> excluded = FeatureIndices(a.exclude);
    c.source = fmt::format("{}, without {}", problems, fmt::join(a.exclude, ","));
    for (int k = 0; k < kNumPoseParams; ++k) {
      std::vector<SigmaSample> samples = SigmaSamplesOf(fit, k);
      for (SigmaSample& s : samples)
        for (int f : excluded) s.features[f] = 0.0;
      SigmaFitReport rep;
      c.weights.row(k) = FitSigmaWeights(samples, a.fit, &rep).transpose();
      (*fit_report)[kPoseParamNames[k]] = ReportJson(rep);
    }
  }
  // The floor reads each sample's own log sigma, which an excluded feature's zero would hide (its
  // weight is 0, so the factor is the same with the feature kept).
  c.translation_floor = a.translation_floor;
  if (a.translation_floor < 0.0) {
    SigmaFitReport rep;
    c.translation_floor = FitTranslationFloor(c, SigmaSamplesOf(fit, kAlpha),
                                              SigmaSamplesOf(fit, kBeta), a.fit, &rep);
    (*fit_report)["translation_floor"] = ReportJson(rep);
  }
  return c;
}

void Dump(const std::vector<SigmaFitProblem>& problems, const std::string& path) {
  std::ofstream out(path);
  out << "seed,motion,configuration,plane_model,param,error";
  for (const std::string& n : SigmaFeatureNames()) out << "," << n;
  out << ",parallax_snr\n";
  for (const SigmaFitProblem& p : problems) {
    if (!p.ok) continue;
    for (int k = 0; k < kNumPoseParams; ++k) {
      out << p.seed << "," << ToString(p.motion) << "," << ToString(p.configuration) << ","
          << (p.plane_model ? 1 : 0) << "," << k << "," << fmt::format("{:.9g}", p.error[k]);
      for (int f = 0; f < kSigmaFeatures; ++f)
        out << "," << fmt::format("{:.9g}", p.features[k][f]);
      out << "," << fmt::format("{:.9g}", p.parallax_snr) << "\n";
    }
  }
  if (!out) throw CommandError(path + ": cannot write the dump");
}

int Run(FitSigmaArgs& a) {
  ResolvePipelineFlags(a.flags, &a.pipeline);
  a.problems.geometric = a.pipeline.geometric;
  try {
    a.problems.Check();
    a.fit.Check();
  } catch (const std::invalid_argument& e) {
    throw CommandError(e.what());
  }
  std::optional<SigmaCorrection> kept;
  if (!a.weights_from.empty()) kept = LoadKeptWeights(a);
  ProgressBar bar(static_cast<size_t>(a.problems.count), "fit-sigma", !a.quiet);
  const std::vector<SigmaFitProblem> all =
      SolveSigmaFitProblems(a.problems, [&bar](int64_t, int64_t) { bar.Advance(); });
  bar.Finish();
  if (!a.dump.empty()) Dump(all, a.dump);
  const auto split = all.begin() + static_cast<long>((1.0 - a.holdout) * all.size());
  const std::vector<SigmaFitProblem> fit(all.begin(), split), held(split, all.end());
  nlohmann::json fit_report = nlohmann::json::object();
  const std::string problems =
      fmt::format("fit-sigma: gencorr seed {}, problems [0, {}) of {}, nu {}", a.problems.seed,
                  split - all.begin(), all.size(), a.fit.student_nu);
  SigmaCorrection c = Fit(fit, problems, a, kept, &fit_report);
  try {
    c.Check();  // a non-finite --translation-floor, say
  } catch (const std::invalid_argument& e) {
    throw CommandError(e.what());
  }
  for (const SigmaFitProblem& p : fit) c.fit_samples += p.ok && !p.plane_model ? 1 : 0;
  const nlohmann::json before = SigmaCoverageReport(held, SigmaCorrection());
  const nlohmann::json after = SigmaCoverageReport(held, c);
  std::cout << fmt::format(
      "fitted on {} solved problems; held out: {} problems (seed {}); translation floor "
      "{:.4g} / rho^2 rad\n",
      c.fit_samples, held.size(), a.problems.seed, c.translation_floor);
  for (const char* g : {"all", "general", "planar", "low_parallax", "plane_model"})
    PrintGroup(g, before[g], after[g]);
  const nlohmann::json report = {
      {"fit", fit_report},
      {"held_out", {{"problems", held.size()}, {"first_order", before}, {"corrected", after}}}};
  std::string err;
  if (!SaveSigmaCorrection(c, report, a.out, &err)) throw CommandError(err);
  std::cout << "wrote " << a.out << "\n";
  return 0;
}

}  // namespace

void AddFitSigmaCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<FitSigmaArgs>();
  CLI::App* sub = app.add_subcommand(
      "fit-sigma",
      "Fit the geometric sigma correction on generated problems with ground truth, report it");
  sub->add_option("--out", args->out, "The correction file (.json)")->required();
  sub->add_option("--count", args->problems.count, "Problems generated and solved")
      ->capture_default_str();
  sub->add_option("--seed", args->problems.seed, "Problem i is CorrespondenceSampleSeed(seed, i)")
      ->capture_default_str();
  sub->add_option("--holdout", args->holdout, "Share of the problems (the last) only measured")
      ->check(CLI::Range(0.05, 0.95))
      ->capture_default_str();
  sub->add_option("--threads", args->problems.num_threads, "Solver threads")->capture_default_str();
  sub->add_option("--ridge", args->fit.ridge, "L2 penalty on the non-bias weights")
      ->capture_default_str();
  sub->add_option("--nu", args->fit.student_nu,
                  "Degrees of freedom of the Student-t error model (0: Gaussian)")
      ->capture_default_str();
  sub->add_option("--exclude", args->exclude, "Features left out of the fit (none: every feature)")
      ->delimiter(',')
      ->capture_default_str();
  sub->add_option("--translation-floor", args->translation_floor,
                  "c of the direction's sigma floor c / rho^2 (rad; < 0: fitted, 0: none)")
      ->capture_default_str();
  sub->add_option("--weights-from", args->weights_from,
                  "Keep this correction file's weights; fit only the translation floor");
  sub->add_option("--dump", args->dump, "Also write every labelled parameter as CSV");
  sub->add_flag("--quiet", args->quiet, "No progress bar");
  AddPipelineFlags(sub, &args->pipeline, &args->flags);
  sub->callback([args, exit_code] { *exit_code = Run(*args); });
}

}  // namespace uafusion::cli
