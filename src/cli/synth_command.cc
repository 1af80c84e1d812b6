// uafusion synth --out DIR [--pairs N] [--seed S] [--preset P|mix] [--motion M|mix]: renders
// seeded synthetic pairs with depth, a SuperGlue pairs file with ground truth, and per-pair
// metadata. The same seed gives the same bytes, whatever --threads.
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "commands.h"
#include "progress_bar.h"
#include "resource_usage.h"
#include "uafusion/data/image_texture.h"
#include "uafusion/data/procedural_texture.h"
#include "uafusion/data/scene_presets.h"
#include "uafusion/util/timer.h"

namespace uafusion::cli {

namespace {

struct SynthArgs {
  std::string out, preset = "indoor", motion = "general";
  int pairs = 4;
  uint64_t seed = 0;
  ViewPairOptions view;
  int supersample = 2;
  int threads = 2;
  double blur = 0.0;
  bool quiet = false;
  bool no_depth = false;
  std::string depth_format = "png16";
  std::string textures;
  int texture_max_side = 512;
};

// png16: 16-bit PNG in millimetres (saturating at 65.535 m), 0 = no depth. tiff: 32-bit float
// TIFF in scene units, exact.
void WriteDepth(const std::string& stem, const cv::Mat& depth, const std::string& format) {
  const std::string path = stem + (format == "png16" ? ".png" : ".tiff");
  bool ok;
  if (format == "png16") {
    cv::Mat mm;
    depth.convertTo(mm, CV_16U, 1000.0);
    ok = cv::imwrite(path, mm);
  } else {
    ok = cv::imwrite(path, depth);
  }
  if (!ok) throw CommandError("cannot write " + path);
}

// Share of view 0's pixels on its largest flat face, and on textured surfaces.
std::pair<double, double> SurfaceShares(const SceneRenderer& scene, const cv::Mat& surface) {
  std::map<int, int> count;
  int textured = 0;
  for (int y = 0; y < surface.rows; ++y)
    for (int x = 0; x < surface.cols; ++x) {
      const int s = surface.at<int>(y, x);
      if (scene.IsFlat(s)) ++count[s];
      textured += scene.IsTextured(s);
    }
  int best = 0;
  for (const auto& [s, n] : count) best = std::max(best, n);
  const double total = static_cast<double>(surface.total());
  return {best / total, textured / total};
}

// --preset or --motion: one name of the enum's table, or mix for all of them in table order.
template <typename E, size_t N>
std::vector<E> Choices(const std::string& flag, const std::string& value,
                       const EnumTable<E, N>& table) {
  std::vector<E> out;
  if (value == "mix") {
    for (const auto& [e, name] : table) out.push_back(e);
    return out;
  }
  const std::optional<E> e = EnumFromString(table, value);
  if (!e) throw CommandError(flag + " must be one of " + EnumNames(table) + " or mix");
  return {*e};
}

// What a synth run draws from, checked before anything is written.
struct SynthPlan {
  std::vector<ScenePreset> presets;                      // one, or all for mix
  std::vector<CameraMotion> motions;                     // one, or all for mix
  std::shared_ptr<const std::vector<cv::Mat>> textures;  // --textures, or null
};

SynthPlan Plan(SynthArgs& a) {
  if (a.pairs < 1) throw CommandError("--pairs must be >= 1");
  if (a.threads < 1) throw CommandError("--threads must be >= 1");
  try {
    a.view.Check();
  } catch (const std::invalid_argument& e) {
    throw CommandError(e.what());
  }
  SynthPlan plan;
  plan.presets = Choices("--preset", a.preset, kScenePresetNames);
  plan.motions = Choices("--motion", a.motion, kCameraMotionNames);
  if (a.depth_format != "png16" && a.depth_format != "tiff")
    throw CommandError("--depth-format must be png16 or tiff");
  if (!a.textures.empty()) {
    std::string err;
    auto t = LoadImageTextures(a.textures, a.texture_max_side, &err);
    if (!t) throw CommandError("--textures: " + err);
    plan.textures = *t;
    a.view.num_image_textures = static_cast<int>(plan.textures->size());
  }
  return plan;
}

// The files every pair adds a line to.
struct SynthOutputs {
  std::ofstream pairs, meta;  // pairs_with_gt.txt, metadata.jsonl
};

SynthOutputs OpenOutputs(const SynthArgs& a) {
  namespace fs = std::filesystem;
  fs::create_directories(fs::path(a.out) / "images");
  SynthOutputs o{std::ofstream(fs::path(a.out) / "pairs_with_gt.txt"),
                 std::ofstream(fs::path(a.out) / "metadata.jsonl")};
  if (!o.pairs || !o.meta) throw CommandError("cannot write into " + a.out);
  o.pairs << fmt::format(
                 "# uafusion synth --pairs {} --seed {} --preset {} --motion {} --width {} "
                 "--height {}\n",
                 a.pairs, a.seed, a.preset, a.motion, a.view.width, a.view.height)
          << "# img0 img1 rot0 rot1 K0[9] K1[9] T_0to1[16] ; X_cam1 = T_0to1 X_cam0\n";
  return o;
}

// One pair's line of the pairs file: no rotation, K0 = K1, and T_0to1 = [R | t].
std::string PairsLine(const std::string names[2], const Camera& cam, const Eigen::Matrix3d& R,
                      const Eigen::Vector3d& t) {
  std::string line = names[0] + " " + names[1] + " 0 0";
  for (int k = 0; k < 2; ++k)
    line +=
        fmt::format(" {:.10g} 0 {:.10g} 0 {:.10g} {:.10g} 0 0 1", cam.fx, cam.cx, cam.fy, cam.cy);
  for (int r = 0; r < 3; ++r)
    line += fmt::format(" {:.12g} {:.12g} {:.12g} {:.12g}", R(r, 0), R(r, 1), R(r, 2), t[r]);
  return line + " 0 0 0 1\n";
}

// Renders pair i's two views, writes their images and depth maps, and returns their names and
// view 0's surface shares (largest flat face, textured).
std::pair<double, double> RenderViews(const SynthArgs& a, const SyntheticViewPair& p, int i,
                                      uint64_t pair_seed, RenderOptions ro, std::string names[2]) {
  namespace fs = std::filesystem;
  std::pair<double, double> shares;
  for (int v = 0; v < 2; ++v) {
    // Per-view photometric change: exposure and sensor noise.
    ro.exposure = 0.9 + 0.2 * HashUnit(MixHash(pair_seed + 10 + v));
    ro.noise_seed = MixHash(pair_seed + 20 + v);
    const RenderedView view =
        p.scene.Render(v ? p.R1 : p.R0, v ? p.t1 : p.t0, p.camera, a.view.width, a.view.height, ro);
    names[v] = fmt::format("images/pair{:05d}_{}.png", i, v);
    if (!cv::imwrite((fs::path(a.out) / names[v]).string(), view.image))
      throw CommandError("cannot write " + names[v]);
    if (!a.no_depth)
      WriteDepth((fs::path(a.out) / fmt::format("images/pair{:05d}_{}_depth", i, v)).string(),
                 view.depth, a.depth_format);
    if (v == 0) shares = SurfaceShares(p.scene, view.surface);
  }
  return shares;
}

// Pair i: its scene and motion drawn from the seed, rendered, and its lines written.
void SynthesizePair(const SynthArgs& a, const SynthPlan& plan, const RenderOptions& ro, int i,
                    SynthOutputs& out) {
  const uint64_t pair_seed = MixHash(a.seed * 1000003ULL + i);
  const ScenePreset preset = plan.presets[MixHash(pair_seed + 1) % plan.presets.size()];
  const CameraMotion motion = plan.motions[MixHash(pair_seed + 2) % plan.motions.size()];
  SyntheticViewPair p = MakeViewPair(preset, motion, pair_seed, a.view);
  if (plan.textures) p.scene.SetImageTextures(plan.textures);
  const Eigen::Matrix3d R = p.R1 * p.R0.transpose();
  const Eigen::Vector3d t = p.t1 - R * p.t0;
  std::string names[2];
  const std::pair<double, double> shares = RenderViews(a, p, i, pair_seed, ro, names);
  out.pairs << PairsLine(names, p.camera, R, t);
  out.meta << nlohmann::json{{"pair", i},
                             {"img0", names[0]},
                             {"img1", names[1]},
                             {"preset", ToString(preset)},
                             {"motion", ToString(motion)},
                             {"baseline", p.baseline},
                             {"rotation_deg", p.rotation_deg},
                             {"dominant_plane_fraction", shares.first},
                             {"textured_fraction", shares.second}}
                  .dump()
           << "\n";
}

int Run(SynthArgs& a) {
  const SynthPlan plan = Plan(a);
  SynthOutputs out = OpenOutputs(a);
  RenderOptions ro;
  ro.supersample = a.supersample;
  ro.num_threads = a.threads;
  ro.blur_sigma = a.blur;
  ProgressBar bar(a.pairs, "synth", !a.quiet);
  const Timer timer;
  for (int i = 0; i < a.pairs; ++i) {
    SynthesizePair(a, plan, ro, i, out);
    bar.Advance();
  }
  bar.Finish();
  const double seconds = timer.ElapsedSeconds();
  std::cout << fmt::format(
      "wrote {} pairs to {} in {:.1f} s ({:.2f} pairs/s), peak RSS {:.0f} MiB\n", a.pairs, a.out,
      seconds, a.pairs / seconds, PeakRssMiB());
  return 0;
}

}  // namespace

void AddSynthCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<SynthArgs>();
  CLI::App* sub =
      app.add_subcommand("synth", "Render seeded synthetic image pairs with exact ground truth");
  sub->add_option("--out", args->out, "Output folder")->required();
  sub->add_option("--pairs", args->pairs, "Number of pairs")->capture_default_str();
  sub->add_option("--seed", args->seed, "Random seed")->capture_default_str();
  sub->add_option("--preset", args->preset, "indoor | object | shapes | planar | mix")
      ->capture_default_str();
  sub->add_option("--motion", args->motion, "general | forward | sideways | rotation | mix")
      ->capture_default_str();
  sub->add_option("--width", args->view.width, "Image width")->capture_default_str();
  sub->add_option("--height", args->view.height, "Image height")->capture_default_str();
  sub->add_option("--fov", args->view.fov_deg, "Horizontal field of view, degrees")
      ->capture_default_str();
  sub->add_option("--baseline", args->view.baseline,
                  "Camera baseline, scene units (0: the preset's)")
      ->capture_default_str();
  sub->add_option("--max-rotation", args->view.max_rotation_deg,
                  "Largest relative rotation, degrees (0: the preset's)")
      ->capture_default_str();
  sub->add_option("--supersample", args->supersample, "Samples per pixel side")
      ->capture_default_str();
  sub->add_option("--blur", args->blur, "Gaussian blur sigma of the images, pixels")
      ->capture_default_str();
  sub->add_option("--threads", args->threads, "Rendering threads")->capture_default_str();
  sub->add_flag("--no-depth", args->no_depth, "Do not write the depth maps");
  sub->add_option("--depth-format", args->depth_format,
                  "png16 (16-bit PNG, millimetres) | tiff (32-bit float, scene units)")
      ->capture_default_str();
  sub->add_option("--textures", args->textures,
                  "Folder of images to use as textures, beside the procedural ones");
  sub->add_option("--texture-share", args->view.image_texture_share,
                  "Share of surfaces given a --textures image")
      ->capture_default_str();
  sub->add_option("--texture-max-side", args->texture_max_side,
                  "Shrink --textures images to at most this many pixels a side")
      ->capture_default_str();
  sub->add_flag("--quiet", args->quiet, "No progress bar");
  sub->callback([args, exit_code] { *exit_code = Run(*args); });
}

}  // namespace uafusion::cli
