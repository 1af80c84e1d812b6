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
#include "uafusion/eval/pose_metrics.h"
#include "uafusion/io/result_json.h"
#include "uafusion/pipeline/network_input.h"

namespace uafusion::cli {

namespace {

struct PoseArgs {
  ImagePairInput input;
  std::string model, draw;
  bool json = false, geometric_only = false;
  ImagePairOptions options;
  PipelineFlags flags;
  GateFlags gate;
};

// Both prepared images side by side with the final inlier matches (the paper's Fig. 7).
void Draw(const std::string& path, const ImagePairResult& r) {
  const cv::Mat &a = r.image0, &b = r.image1;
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

// Where the plane model has another likely minimum (the planar twin): how far it is and how
// likely, since the sigma then spans both. `chosen`: the minimum the fusion used (0: the solver's).
void NotePlanarTwin(const GeometricPoseResult& g, int chosen) {
  for (size_t k = 1; k < g.minima.size(); ++k) {
    const PoseErrors apart = ComputePoseErrors(PoseFromTheta(g.minima[k].theta), g.pose);
    std::cout << fmt::format(
        "note: the plane has another likely minimum (its twin), {:.2f} deg of rotation and {:.2f} "
        "deg of translation direction away, weight {:.2f} on the plane's points and {:.2f} with "
        "the points off it; the sigma spans both (--json lists them under \"minima\")\n",
        apart.rot_deg, apart.trans_deg, g.minima[k].weight, g.minima[k].selection_weight);
  }
  if (chosen > 0)
    std::cout << fmt::format(
        "note: the network chose geometry's minimum {} (the twin) for the fusion; the geometric "
        "row below is the solver's own\n",
        chosen);
}

// The geometric pose alone: --geometric-only, no model, or a build without LibTorch. `fallback`
// says which.
void PrintGeometricOnly(const PoseArgs& a, const ImagePairResult& r, const std::string& fallback) {
  const GeometricPoseResult& g = r.geometric;
  if (!g.ok()) throw CommandError("no pose: " + g.message + " (and " + fallback + ")");
  if (a.json) {
    const RecordLabel label{a.input.image0, a.input.image1, "geometric", fallback};
    std::cout << LabeledRecordToJson(label, GeometricRecordToJson(r)).dump(2) << "\n";
    return;
  }
  std::cout << "note: " << fallback << "\n";
  NotePlanarTwin(g, 0);
  PrintGeometric(g);
  std::cout << DescribeGeometricSigma(g) << "\n";
  std::cout << fmt::format("inliers {}  time ms: match {:.1f} geometric {:.1f} total {:.1f}\n",
                           g.num_inliers, r.match_ms, g.timings.total_ms(),
                           r.match_ms + g.timings.total_ms());
}

#ifdef UAFUSION_WITH_TORCH
// Loads the model into *net, or says why the pose is geometric only: --geometric-only, or no
// --model and no shipped model. A --model that does not load is an error.
std::string ChooseNetwork(const PoseArgs& a, std::optional<PoseNet>* net) {
  if (a.geometric_only) return "--geometric-only: geometric pose only";
  const std::string path = a.model.empty() ? DefaultModelPath() : a.model;
  if (a.model.empty() && !std::filesystem::exists(path))
    return "no model at " + path + " (give --model): geometric pose only";
  *net = LoadNetworkOrThrow(path, a.gate);
  return "";
}

NetworkEstimate EstimateNetwork(PoseNet& net, const LoadedImagePair& in, const ImagePairResult& r) {
  const NetConfig& cfg = net->config();
  const NetworkInput input = MakeNetworkInput(r, in.image0, in.image1, in.camera0, in.camera1, 0, 0,
                                              {cfg.image_width, cfg.image_height});
  return EstimateWithNetwork(net, input);
}

// The three estimates side by side, per parameter, with the one that dominates the fusion.
void PrintParameterTable(const GeometricPoseResult& g, const NetworkEstimate& e) {
  const double d = 180.0 / M_PI;
  std::cout << fmt::format("{:<6} {:>10} {:>9} | {:>10} {:>9} | {:>10} {:>9} | {}\n", "param",
                           "geo(deg)", "sigma", "dnn(deg)", "sigma", "fused", "sigma",
                           "dominated by");
  const PoseVector lg = g.ok() ? e.lambda_g : PoseVector::Zero();
  // A failed geometric stage has no pose to show (its last iterate may be the one it refused).
  const auto geo = [&](int i) { return g.ok() ? fmt::format("{:>10.4f}", g.theta[i] * d) : "-"; };
  for (int i = 0; i < kNumPoseParams; ++i)
    std::cout << fmt::format("{:<6} {:>10} {} | {:>10.4f} {} | {:>10.4f} {} | {} ({:.0f}%)\n",
                             kPoseParamNames[i], geo(i), Sigma(lg[i]), e.theta_d[i] * d,
                             Sigma(e.lambda_d[i]), e.theta_f[i] * d, Sigma(e.lambda_f[i]),
                             e.weight_g[i] >= 0.5 ? "geometry" : "network",
                             100.0 * std::max(e.weight_g[i], 1.0 - e.weight_g[i]));
}

void PrintFused(const ImagePairResult& r, const NetworkEstimate& e) {
  const GeometricPoseResult& g = r.geometric;
  if (!g.ok())
    std::cout << "note: geometry failed (" << g.message << "); the network's pose is used\n";
  if (e.network_rejected())
    std::cout << fmt::format(
        "note: the network disagrees with geometry beyond their joint sigma (chi2 {:.1f} > "
        "{:.1f}, gate {}): geometry's pose and sigma are kept where it was rejected\n",
        e.gate == "pair" ? e.gate_chi2.sum() : e.gate_chi2.maxCoeff(), e.gate_threshold, e.gate);
  if (g.ok()) NotePlanarTwin(g, e.geometric_minimum);
  const RelativePose f = PoseFromTheta(e.theta_f);
  std::cout << "fused cam1_from_cam0 (x1 = R x0 + t, t unit):\n";
  for (int i = 0; i < 3; ++i)
    std::cout << fmt::format("  R [{:+.6f} {:+.6f} {:+.6f}]   t [{:+.6f}]\n", f.R(i, 0), f.R(i, 1),
                             f.R(i, 2), f.t[i]);
  if (e.calibrated)
    std::cout << fmt::format("sigma calibrated by `uafusion calibrate` on {} pairs of {}\n",
                             e.calibration_pairs, e.calibration_source);
  if (g.ok()) std::cout << DescribeGeometricSigma(g) << "\n";
  PrintParameterTable(g, e);
  std::string inv, cov;
  for (int i = 0; i < kNumPoseParams; ++i) {
    inv += fmt::format(" {} {:.4g}", kPoseParamNames[i], e.lambda_f[i]);
    // The fusion is per parameter: the covariance is diagonal (as in the JSON's covariance_f).
    cov += fmt::format(" {:.4g}", e.lambda_f[i] > 0 ? 1.0 / e.lambda_f[i] : 0.0);
  }
  std::cout << "fused 1/sigma^2 (1/rad^2):" << inv << "\n"
            << "fused covariance (rad^2) = diag(" << cov.substr(1)
            << "): the fusion is per parameter, so off-diagonal terms are 0\n";
  std::cout << fmt::format(
      "sigma in degrees; inliers {}  time ms: match {:.1f} geometric {:.1f} network {:.1f} total "
      "{:.1f}\n",
      g.num_inliers, r.match_ms, g.timings.total_ms(), e.ms,
      r.match_ms + g.timings.total_ms() + e.ms);
}
#endif

int Run(PoseArgs& a) {
  ResolvePipelineFlags(a.flags, &a.options);
  const LoadedImagePair in = LoadImagePair(a.input, a.options);
  // The first SIFT's page faults are mapped on the other core while the model loads: a no-op
  // where LoadImagePair's mapping from the headers' sizes covers the pair already.
  if (!in.matches) StartPrefaultForImageSizes(in.image0.size(), in.image1.size(), a.options);
#ifdef UAFUSION_WITH_TORCH
  std::optional<PoseNet> net;
  const std::string fallback = ChooseNetwork(a, &net);
#else
  const std::string fallback = "built without LibTorch: geometric pose only";
#endif
  const ImagePairResult r = SolveImagePair(in.image0, in.image1, in.camera0, in.camera1, a.options,
                                           in.matches ? &*in.matches : nullptr);
  if (!a.draw.empty()) Draw(a.draw, r);
  if (!fallback.empty()) {
    PrintGeometricOnly(a, r, fallback);
    NoteWeakConsensus(r.geometric, a.options.geometric);
    NoteSigmaCorrection(a.flags, a.options.geometric);
    return 0;
  }
#ifdef UAFUSION_WITH_TORCH
  const NetworkEstimate e = EstimateNetwork(*net, in, r);
  // Never a NaN pose with exit 0 (the network alone, on garbage input, can give one).
  if (!e.theta_f.allFinite() || !e.lambda_f.allFinite())
    throw CommandError("no pose: the fused pose is not finite (degenerate input)");
  if (a.json) {
    const RecordLabel label{a.input.image0, a.input.image1, "fused", ""};
    std::cout << LabeledRecordToJson(label, NetworkRecordToJson(r, e)).dump(2) << "\n";
  } else {
    PrintFused(r, e);
  }
  NoteWeakConsensus(r.geometric, a.options.geometric);
  NoteSigmaCorrection(a.flags, a.options.geometric);
  NoteCalibrationGeometry((*net)->calibration(), a.options.geometric);
#endif
  return 0;
}

}  // namespace

void AddPoseCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<PoseArgs>();
  CLI::App* sub = app.add_subcommand(
      "pose", "Relative pose with uncertainty: geometry and the network, fused (the main job)");
  AddImagePairArgs(sub, &args->input);
  sub->add_option("--model", args->model, "Model file (default: " + DefaultModelPath() + ")");
  sub->add_flag("--geometric-only", args->geometric_only, "Skip the network");
  AddGateFlags(sub, &args->gate);
  AddMinimumFlag(sub, &args->gate);
  sub->add_option("--draw", args->draw, "Write the pair with its inlier matches (PNG)");
  sub->add_flag("--json", args->json, "Print JSON");
  AddPipelineFlags(sub, &args->options, &args->flags);
  sub->callback([args, exit_code] { *exit_code = Run(*args); });
}

}  // namespace uafusion::cli
