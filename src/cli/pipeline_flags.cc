#include "pipeline_flags.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <thread>

#include "commands.h"
#include "shipped_files.h"
#include "uafusion/features/image_loading.h"
#include "uafusion/features/match_import.h"
#include "uafusion/io/calibration_geometry.h"
#include "uafusion/io/sigma_correction_file.h"

namespace uafusion::cli {

Camera ParseCameraFlag(const std::string& text, const std::string& flag) {
  const auto c = Camera::Parse(text);
  if (!c) throw CommandError(flag + " must be fx,fy,cx,cy (got '" + text + "')");
  if (!c->IsValid())
    throw CommandError(flag +
                       " needs focal lengths in [0.001, 1e8] px and |cx|, |cy| <= 1e8 (got '" +
                       text + "')");
  return *c;
}

void AddImagePairArgs(CLI::App* app, ImagePairInput* in) {
  app->add_option("IMG0", in->image0, "First image (camera 0, the reference)")->required();
  app->add_option("IMG1", in->image1, "Second image (camera 1)")->required();
  app->add_option("--K0", in->k0, "Intrinsics of image 0: fx,fy,cx,cy (pixels)")->required();
  app->add_option("--K1", in->k1, "Intrinsics of image 1 (default: --K0)");
  app->add_option("--matches", in->matches,
                  "Import matches (.txt 'x0 y0 x1 y1 [score]' or SuperGlue .npz)");
}

LoadedImagePair LoadImagePair(const ImagePairInput& in, const ImagePairOptions& options) {
  LoadedImagePair p;
  p.camera0 = ParseCameraFlag(in.k0, "--K0");
  p.camera1 = in.k1.empty() ? p.camera0 : ParseCameraFlag(in.k1, "--K1");
  // SIFT will run: its heap is mapped on the other core while the images decode, as far as the
  // mapping main.cc starts before the libraries initialize does not cover it already (a pair
  // larger than 640x480, or a build without that mapping; docs/results.md).
  if (in.matches.empty()) {
    const std::optional<cv::Size> size0 = ReadImageSize(in.image0);
    const std::optional<cv::Size> size1 = ReadImageSize(in.image1);
    if (size0 && size1) StartPrefaultForImageSizes(*size0, *size1, options);
  }
  std::string err;
  std::optional<cv::Mat> img = ReadImage(in.image0, &err);
  if (!img) throw CommandError(err);
  p.image0 = *img;
  img = ReadImage(in.image1, &err);
  if (!img) throw CommandError(err);
  p.image1 = *img;
  if (in.k1.empty() && p.image0.size() != p.image1.size())
    throw CommandError(fmt::format(
        "the images differ in size ({}x{} and {}x{}) but only --K0 was given; give --K1",
        p.image0.cols, p.image0.rows, p.image1.cols, p.image1.rows));
  if (!in.matches.empty()) {
    p.matches = ImportMatches(in.matches, &err);
    if (!p.matches) throw CommandError(err);
  }
  return p;
}

void AddPipelineFlags(CLI::App* app, ImagePairOptions* o, PipelineFlags* f) {
  app->add_option("--max-side", o->max_side, "Resize so the longer side is at most this (0: never)")
      ->capture_default_str();
  app->add_option("--max-features", o->sift.max_features, "SIFT keypoints per image")
      ->capture_default_str();
  app->add_option("--ratio", o->sift.ratio, "Lowe ratio test threshold")->capture_default_str();
  app->add_flag("--root-sift", o->sift.root_sift,
                "Match RootSIFT descriptors (L1-normalized, square-rooted: COLMAP's default)");
  app->add_option("--ransac", f->ransac,
                  "ransac | lmeds | usac | magsac | usac-accurate | lo-ransac (ours)")
      ->capture_default_str();
  app->add_option("--threshold", o->geometric.ransac.threshold_px,
                  "RANSAC inlier threshold, pixels (of the original images for imported matches)")
      ->capture_default_str();
  app->add_option("--ba-loss", f->loss, "none | huber | cauchy | soft_l1")->capture_default_str();
  app->add_option("--ba-solver", f->ba_solver,
                  "schur_lm (ours, the default) | ceres (Ceres' DENSE_SCHUR): the same optimum")
      ->capture_default_str();
  app->add_option("--ba-max-iterations", o->geometric.ba.max_iterations, "BA iteration cap")
      ->capture_default_str();
  app->add_flag("--no-reselect", f->no_reselect,
                "Keep RANSAC's inliers (no sigma-based re-selection)");
  app->add_flag("--keep-last-valid-round", o->geometric.keep_last_valid_round,
                "Where re-selection ends with too few inliers or an unconverged BA, keep the last "
                "round that had neither (default: such a pair fails)");
  app->add_option("--max-log10-nfa", o->geometric.max_log10_nfa,
                  "A pose whose consensus chance explains fails: the a-contrario log10 NFA of its "
                  "inliers among all matches must be below this (0: under one chance consensus "
                  "expected; 1e9: no test)")
      ->capture_default_str();
  app->add_flag("--unconverged-ba-fails", o->geometric.unconverged_ba_fails,
                "A BA that hits its iteration cap fails the pair (default: its last iterate is "
                "the pose, with its sigma, as Ceres' IsSolutionUsable)");
  o->geometric.num_threads = DefaultSolverThreads();
  app->add_option("--solver-threads", o->geometric.num_threads,
                  "Threads for the geometric stage's independent fits (planar scenes); the pose "
                  "does not depend on it")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app->add_flag("--no-planar-model", f->no_planar_model,
                "Free-point BA everywhere (default: the plane model where GRIC prefers it)");
  app->add_flag(
      "--unscaled", f->unscaled,
      "Paper's Lambda = J^T J with unit pixel noise (default: scaled by the residual variance)");
  app->add_option("--sigma-correction", f->sigma_correction,
                  "Geometric sigma correction (uafusion fit-sigma): a file, none (the first-order "
                  "sigma), or auto (" +
                      DefaultSigmaCorrectionPath() + " when it exists)")
      ->capture_default_str();
}

int DefaultSolverThreads() {
  // The fits it spreads are a handful: more threads than that only cost their start.
  return static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 4u));
}

std::string DefaultSigmaCorrectionPath() {
  return FindShippedFile("geometric_sigma.json", "UAFUSION_SIGMA_CORRECTION");
}

void ResolvePipelineFlags(const PipelineFlags& f, ImagePairOptions* o) {
  const auto method = RansacMethodFromString(f.ransac);
  if (!method) throw CLI::ValidationError("--ransac", "unknown method '" + f.ransac + "'");
  o->geometric.ransac.method = *method;
  const auto loss = RobustLossFromString(f.loss);
  if (!loss) throw CLI::ValidationError("--ba-loss", "unknown loss '" + f.loss + "'");
  o->geometric.ba.loss = *loss;
  const auto solver = BaSolverFromString(f.ba_solver);
  if (!solver) throw CLI::ValidationError("--ba-solver", "unknown solver '" + f.ba_solver + "'");
  o->geometric.ba.solver = *solver;
  if (f.no_reselect) o->geometric.reselect_iterations = 0;
  if (f.no_planar_model) o->geometric.planar_model = false;
  o->geometric.uncertainty.scale_by_residual_variance = !f.unscaled;
  std::string err;
  const auto correction =
      ResolveSigmaCorrection(f.sigma_correction, DefaultSigmaCorrectionPath(), f.unscaled, &err);
  if (!correction) throw CommandError("--sigma-correction: " + err);
  o->geometric.sigma_correction = *correction;
}

void NoteSigmaCorrection(const PipelineFlags& f, const GeometricPoseOptions& o) {
  const std::string shipped = DefaultSigmaCorrectionPath();
  if (f.sigma_correction == "auto" && !f.unscaled && !std::filesystem::exists(shipped))
    std::cerr << "note: no geometric sigma correction: " << shipped
              << " was not found, so sigma_g is the first-order one (several times too small on "
                 "real pairs); give --sigma-correction FILE, or none to say so\n";
  const std::string mismatch = SigmaCorrectionRansacMismatch(o.sigma_correction, o.ransac.method);
  if (!mismatch.empty()) std::cerr << "note: " << mismatch << "\n";
}

void NoteWeakConsensus(const GeometricPoseResult& g, const GeometricPoseOptions& o) {
  constexpr double strict = GeometricPoseOptions::kStrictLog10Nfa;
  if (!g.ok() || !std::isfinite(g.log10_nfa) || g.log10_nfa < strict || o.max_log10_nfa <= strict)
    return;
  std::cerr << fmt::format(
      "note: a weak consensus ({} inliers of {} matches, log10 NFA {:.1f}): chance would rarely "
      "give it if wrong matches were uniform, but on real pairs with repeated texture such poses "
      "were often wrong; --max-log10-nfa {:g} refuses them (docs/results.md)\n",
      g.num_inliers, g.inlier_mask.size(), g.log10_nfa, strict);
}

void NoteCalibrationGeometry(const std::optional<SigmaCalibration>& calibration,
                             const GeometricPoseOptions& o) {
  if (!calibration) return;
  const std::string mismatch = CalibrationGeometryMismatch(*calibration, o);
  if (!mismatch.empty()) std::cerr << "note: " << mismatch << "\n";
}

std::string DescribeGeometricSigma(const GeometricPoseResult& g) {
  if (g.planar_model_taken)  // any correction is fitted on the free-point model's sigma
    return "geometric sigma: the plane model's own (a sigma correction applies to the free-point "
           "model's only)";
  if (g.sigma_correction.empty())
    return "geometric sigma: first order (no sigma correction; --sigma-correction FILE adds one)";
  const PoseVector& s = g.sigma_scale;
  return fmt::format(
      "geometric sigma corrected by {} (uafusion fit-sigma), factors {:.2f} {:.2f} {:.2f} {:.2f} "
      "{:.2f}",
      g.sigma_correction, s[0], s[1], s[2], s[3], s[4]);
}

}  // namespace uafusion::cli
