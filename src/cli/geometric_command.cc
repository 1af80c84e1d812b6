// uafusion geometric IMG0 IMG1 --K0 fx,fy,cx,cy [--K1 ...] [--matches FILE] [--json]
#include <fmt/format.h>

#include <iostream>

#include "commands.h"
#include "pipeline_flags.h"
#include "uafusion/io/result_json.h"

namespace uafusion::cli {

namespace {

struct GeometricArgs {
  ImagePairInput input;
  bool json = false;
  ImagePairOptions options;
  PipelineFlags flags;
};

void PrintText(const ImagePairResult& r) {
  const GeometricPoseResult& g = r.geometric;
  const auto& u = g.uncertainty;
  std::cout << fmt::format("matches {}  RANSAC inliers {}  final inliers {}  configuration {}\n",
                           g.num_matches, g.num_ransac_inliers, g.num_inliers,
                           ToString(g.configuration));
  std::cout << "cam1_from_cam0 (x1 = R x0 + t):\n";
  for (int i = 0; i < 3; ++i)
    std::cout << fmt::format("  R [{:+.6f} {:+.6f} {:+.6f}]   t [{:+.6f}]\n", g.pose.R(i, 0),
                             g.pose.R(i, 1), g.pose.R(i, 2), g.pose.t[i]);
  const double d = 180.0 / M_PI;
  std::cout << fmt::format("{:<7} {:>12} {:>16} {:>12}\n", "param", "value(deg)",
                           "1/sigma^2(1/rad2)", "sigma(deg)");
  for (int i = 0; i < kNumPoseParams; ++i) {
    const double lam = u.inverse_variances[i];
    std::cout << fmt::format(
        "{:<7} {:>12.5f} {:>16.5g} {:>12}\n", kPoseParamNames[i], g.theta[i] * d, lam,
        lam > 0 ? fmt::format("{:.5f}", d / std::sqrt(lam)) : std::string("unobservable"));
  }
  std::cout << DescribeGeometricSigma(g) << "\n";
  if (u.rank_deficient)
    std::cout << "warning: the pose is not fully observable (rank-deficient information)\n";
  else if (u.ill_conditioned)
    std::cout << fmt::format("warning: ill-conditioned information (condition number {:.3g})\n",
                             u.condition_number);
  std::cout << fmt::format("residual sigma {:.3f} px, BA {} iterations, RMS {:.3f} -> {:.3f} px\n",
                           g.inlier_sigma_px, g.ba_report.iterations, g.ba_report.initial_rms_px,
                           g.ba_report.final_rms_px);
  std::cout << fmt::format(
      "time ms: match {:.1f}  ransac {:.1f}  refine {:.1f}  uncertainty {:.3f}\n", r.match_ms,
      g.timings.ransac_ms, g.timings.refine_ms, g.timings.uncertainty_ms);
}

int Run(GeometricArgs& a) {
  ResolvePipelineFlags(a.flags, &a.options);
  const LoadedImagePair in = LoadImagePair(a.input, a.options);
  const ImagePairResult r = SolveImagePair(in.image0, in.image1, in.camera0, in.camera1, a.options,
                                           in.matches ? &*in.matches : nullptr);
  if (!r.geometric.ok()) throw CommandError("no pose: " + r.geometric.message);
  if (a.json) {
    const RecordLabel label{a.input.image0, a.input.image1, "geometric", ""};
    std::cout << LabeledRecordToJson(label, GeometricRecordToJson(r)).dump(2) << "\n";
  } else {
    PrintText(r);
  }
  NoteWeakConsensus(r.geometric, a.options.geometric);
  NoteSigmaCorrection(a.flags, a.options.geometric);
  return 0;
}

}  // namespace

void AddGeometricCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<GeometricArgs>();
  CLI::App* sub = app.add_subcommand(
      "geometric", "5-point RANSAC + BA pose and its Schur-complement uncertainty");
  AddImagePairArgs(sub, &args->input);
  sub->add_flag("--json", args->json, "Print JSON");
  AddPipelineFlags(sub, &args->options, &args->flags);
  sub->callback([args, exit_code] { *exit_code = Run(*args); });
}

}  // namespace uafusion::cli
