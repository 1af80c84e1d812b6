// uafusion pose IMG0 IMG1 --K0 fx,fy,cx,cy [--K1 ...] [--matches FILE] [--model M]
//                [--geometric-only] [--json] [--draw out.png]
// The main job: the geometric pose and its uncertainty, the network's, and their fusion.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.h"
#include "network_flags.h"
#include "pipeline_flags.h"
#include "uafusion/data/prepare_cache.h"
#include "uafusion/features/image_loading.h"
#include "uafusion/features/match_import.h"
#include "uafusion/io/result_json.h"

namespace uafusion::cli {

namespace {

struct PoseArgs {
  std::string image0, image1, k0, k1, matches, model, draw;
  bool json = false, geometric_only = false;
  ImagePairOptions options;
  PipelineFlags flags;
};

// Both prepared images side by side with the final inlier matches (the paper's Fig. 7).
void Draw(const std::string& path, const cv::Mat& a, const cv::Mat& b, const ImagePairResult& r) {
  const int h = std::max(a.rows, b.rows);
  cv::Mat canvas(h, a.cols + b.cols, CV_8UC3, cv::Scalar(0, 0, 0));
  a.copyTo(canvas(cv::Rect(0, 0, a.cols, a.rows)));
  b.copyTo(canvas(cv::Rect(a.cols, 0, b.cols, b.rows)));
  const std::vector<bool>& in = r.geometric.inlier_mask;
  for (size_t i = 0; i < r.matches.size(); ++i) {
    const bool inlier = i < in.size() && in[i];
    const cv::Point p0(cvRound(r.matches.x0[i].x()), cvRound(r.matches.x0[i].y()));
    const cv::Point p1(cvRound(r.matches.x1[i].x()) + a.cols, cvRound(r.matches.x1[i].y()));
    if (inlier) cv::line(canvas, p0, p1, cv::Scalar(0, 220, 0), 1, cv::LINE_AA);
    cv::circle(canvas, p0, 2, inlier ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 0, 220), -1);
    cv::circle(canvas, p1, 2, inlier ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 0, 220), -1);
  }
  if (!cv::imwrite(path, canvas)) throw CommandError("cannot write " + path);
}

std::string Sigma(double lambda) {
  return lambda > 0 ? fmt::format("{:9.4f}", 180.0 / M_PI / std::sqrt(lambda)) : "        -";
}

void PrintGeometric(const GeometricPoseResult& g) {
  const double d = 180.0 / M_PI;
  std::cout << fmt::format("{:<6} {:>10} {:>9}\n", "param", "geo(deg)", "sigma");
  for (int i = 0; i < kNumPoseParams; ++i)
    std::cout << fmt::format("{:<6} {:>10.4f} {}\n", kPoseParamNames[i], g.theta[i] * d,
                             Sigma(g.uncertainty.inverse_variances[i]));
}

int Run(PoseArgs& a) {
  ResolvePipelineFlags(a.flags, &a.options);
  const Camera c0 = ParseCameraFlag(a.k0, "--K0");
  const Camera c1 = a.k1.empty() ? c0 : ParseCameraFlag(a.k1, "--K1");
  std::string err;
  const auto img0 = ReadImage(a.image0, &err);
  if (!img0) throw CommandError(err);
  const auto img1 = ReadImage(a.image1, &err);
  if (!img1) throw CommandError(err);
  if (a.k1.empty() && img0->size() != img1->size())
    throw CommandError(fmt::format(
        "the images differ in size ({}x{} and {}x{}) but only --K0 was given; give --K1",
        img0->cols, img0->rows, img1->cols, img1->rows));
  std::optional<Correspondences> imported;
  if (!a.matches.empty()) {
    imported = ImportMatches(a.matches, &err);
    if (!imported) throw CommandError(err);
  }
  const ImagePairResult r =
      SolveImagePair(*img0, *img1, c0, c1, a.options, imported ? &*imported : nullptr);
  const GeometricPoseResult& g = r.geometric;
  if (!a.draw.empty()) {
    const PreparedImage p0 = PrepareImage(*img0, c0, 0, a.options.max_side);
    const PreparedImage p1 = PrepareImage(*img1, c1, 0, a.options.max_side);
    Draw(a.draw, p0.image, p1.image, r);
  }
  std::string fallback;
#ifdef UAFUSION_WITH_TORCH
  std::optional<PoseNet> net;
  if (!a.geometric_only) {
    const std::string path = a.model.empty() ? DefaultModelPath() : a.model;
    if (a.model.empty() && !std::filesystem::exists(path))
      fallback = "no model at " + path + " (give --model): geometric pose only";
    else
      net = LoadNetworkOrThrow(path);
  } else {
    fallback = "--geometric-only: geometric pose only";
  }
#else
  fallback = "built without LibTorch: geometric pose only";
#endif
  const double geo_ms = g.timings.total_ms();
  if (!fallback.empty()) {
    if (!g.ok()) throw CommandError("no pose: " + g.message + " (and " + fallback + ")");
    if (a.json) {
      nlohmann::json j = GeometricResultToJson(g);
      j["img0"] = a.image0;
      j["img1"] = a.image1;
      j["method"] = "geometric";
      j["note"] = fallback;
      j["timings_ms"]["match"] = r.match_ms;
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << "note: " << fallback << "\n";
      PrintGeometric(g);
      std::cout << fmt::format("inliers {}  time ms: match {:.1f} geometric {:.1f}\n",
                               g.num_inliers, r.match_ms, geo_ms);
    }
    return 0;
  }
#ifdef UAFUSION_WITH_TORCH
  PairRecord rec;
  rec.image0 = a.image0;
  rec.image1 = a.image1;
  rec.camera0 = c0;
  rec.camera1 = c1;
  const NetConfig& cfg = (*net)->config();
  const CachedPair cp =
      CachedPairFromSolution(rec, 0, *img0, *img1, r, cfg.image_width, cfg.image_height);
  const NetworkEstimate e = EstimateWithNetwork(*net, cp);
  nlohmann::json j = NetworkEstimateToJson(r, e);
  j["img0"] = a.image0;
  j["img1"] = a.image1;
  j["method"] = "fused";
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  if (!g.ok())
    std::cout << "note: geometry failed (" << g.message << "); the network's pose is used\n";
  const RelativePose f = PoseFromTheta(e.theta_f);
  std::cout << "fused cam1_from_cam0 (x1 = R x0 + t, t unit):\n";
  for (int i = 0; i < 3; ++i)
    std::cout << fmt::format("  R [{:+.6f} {:+.6f} {:+.6f}]   t [{:+.6f}]\n", f.R(i, 0), f.R(i, 1),
                             f.R(i, 2), f.t[i]);
  const double d = 180.0 / M_PI;
  std::cout << fmt::format("{:<6} {:>10} {:>9} | {:>10} {:>9} | {:>10} {:>9} | {}\n", "param",
                           "geo(deg)", "sigma", "dnn(deg)", "sigma", "fused", "sigma",
                           "dominated by");
  const PoseVector lg = g.ok() ? g.uncertainty.inverse_variances : PoseVector::Zero();
  for (int i = 0; i < kNumPoseParams; ++i)
    std::cout << fmt::format("{:<6} {:>10.4f} {} | {:>10.4f} {} | {:>10.4f} {} | {} ({:.0f}%)\n",
                             kPoseParamNames[i], g.theta[i] * d, Sigma(lg[i]), e.theta_d[i] * d,
                             Sigma(e.lambda_d[i]), e.theta_f[i] * d, Sigma(e.lambda_f[i]),
                             e.weight_g[i] >= 0.5 ? "geometry" : "network",
                             100.0 * std::max(e.weight_g[i], 1.0 - e.weight_g[i]));
  std::cout << fmt::format(
      "sigma in degrees; inliers {}  time ms: match {:.1f} geometric {:.1f} network {:.1f}\n",
      g.num_inliers, r.match_ms, geo_ms, e.ms);
#endif
  return 0;
}

}  // namespace

void AddPoseCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<PoseArgs>();
  CLI::App* sub = app.add_subcommand(
      "pose", "Relative pose with uncertainty: geometry and the network, fused (the main job)");
  sub->add_option("IMG0", args->image0, "First image (camera 0, the reference)")->required();
  sub->add_option("IMG1", args->image1, "Second image (camera 1)")->required();
  sub->add_option("--K0", args->k0, "Intrinsics of image 0: fx,fy,cx,cy (pixels)")->required();
  sub->add_option("--K1", args->k1, "Intrinsics of image 1 (default: --K0)");
  sub->add_option("--matches", args->matches,
                  "Import matches (.txt 'x0 y0 x1 y1 [score]' or SuperGlue .npz)");
  sub->add_option("--model", args->model, "Model file (default: " + DefaultModelPath() + ")");
  sub->add_flag("--geometric-only", args->geometric_only, "Skip the network");
  sub->add_option("--draw", args->draw, "Write the pair with its inlier matches (PNG)");
  sub->add_flag("--json", args->json, "Print JSON");
  AddPipelineFlags(sub, &args->options, &args->flags);
  sub->callback([args, exit_code] { *exit_code = Run(*args); });
}

}  // namespace uafusion::cli
