// uafusion geometric IMG0 IMG1 --K0 fx,fy,cx,cy [--K1 ...] [--matches FILE] [--json]
#include <fmt/format.h>

#include <iostream>

#include "commands.h"
#include "pipeline_flags.h"
#include "uafusion/features/image_loading.h"
#include "uafusion/features/match_import.h"
#include "uafusion/io/result_json.h"

namespace uafusion::cli {

namespace {

struct GeometricArgs {
  std::string image0, image1, k0, k1, matches;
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
  const Camera c0 = ParseCameraFlag(a.k0, "--K0");
  const Camera c1 = a.k1.empty() ? c0 : ParseCameraFlag(a.k1, "--K1");
  std::string err;
  const auto img0 = ReadImage(a.image0, &err);
  if (!img0) throw CommandError(err);
  const auto img1 = ReadImage(a.image1, &err);
  if (!img1) throw CommandError(err);
  std::optional<Correspondences> imported;
  if (!a.matches.empty()) {
    imported = ImportMatches(a.matches, &err);
    if (!imported) throw CommandError(err);
  }
  const ImagePairResult r =
      SolveImagePair(*img0, *img1, c0, c1, a.options, imported ? &*imported : nullptr);
  if (!r.geometric.ok()) throw CommandError("no pose: " + r.geometric.message);
  if (a.json) {
    nlohmann::json j = GeometricResultToJson(r.geometric);
    j["img0"] = a.image0;
    j["img1"] = a.image1;
    j["method"] = "geometric";
    j["timings_ms"]["match"] = r.match_ms;
    j["time_ms"] = j["time_ms"].get<double>() + r.match_ms;
    std::cout << j.dump(2) << "\n";
  } else {
    PrintText(r);
  }
  return 0;
}

}  // namespace

void AddGeometricCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<GeometricArgs>();
  CLI::App* sub = app.add_subcommand(
      "geometric", "5-point RANSAC + BA pose and its Schur-complement uncertainty");
  sub->add_option("IMG0", args->image0, "First image (camera 0, the reference)")->required();
  sub->add_option("IMG1", args->image1, "Second image (camera 1)")->required();
  sub->add_option("--K0", args->k0, "Intrinsics of image 0: fx,fy,cx,cy (pixels)")->required();
  sub->add_option("--K1", args->k1, "Intrinsics of image 1 (default: --K0)");
  sub->add_option("--matches", args->matches,
                  "Import matches (.txt 'x0 y0 x1 y1 [score]' or SuperGlue .npz)");
  sub->add_flag("--json", args->json, "Print JSON");
  AddPipelineFlags(sub, &args->options, &args->flags);
  sub->callback([args, exit_code] { *exit_code = Run(*args); });
}

}  // namespace uafusion::cli
