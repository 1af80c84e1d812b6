// uafusion synth --out DIR [--pairs N] [--seed S] [--preset P|mix] [--motion M|mix]: renders
// seeded synthetic pairs with depth, a SuperGlue pairs file with ground truth, and per-pair
// metadata. The same seed gives the same bytes, whatever --threads.
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <chrono>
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

template <typename T>
std::vector<T> Choices(const std::string& flag, const std::string& value,
                       const std::vector<std::string>& all,
                       std::optional<T> (*parse)(const std::string&)) {
  std::vector<T> out;
  for (const std::string& name : value == "mix" ? all : std::vector<std::string>{value}) {
    const auto v = parse(name);
    if (!v)
      throw CommandError(flag + " must be one of " + fmt::format("{}", fmt::join(all, ", ")) +
                         " or mix");
    out.push_back(*v);
  }
  return out;
}

int Run(SynthArgs& a) {
  if (a.pairs < 1) throw CommandError("--pairs must be >= 1");
  if (a.threads < 1) throw CommandError("--threads must be >= 1");
  try {
    a.view.Check();
  } catch (const std::invalid_argument& e) {
    throw CommandError(e.what());
  }
  const auto presets = Choices<ScenePreset>(
      "--preset", a.preset, {"indoor", "object", "shapes", "planar"}, ScenePresetFromString);
  const auto motions = Choices<CameraMotion>(
      "--motion", a.motion, {"general", "forward", "sideways", "rotation"}, CameraMotionFromString);
  if (a.depth_format != "png16" && a.depth_format != "tiff")
    throw CommandError("--depth-format must be png16 or tiff");
  std::shared_ptr<const std::vector<cv::Mat>> textures;
  if (!a.textures.empty()) {
    std::string err;
    auto t = LoadImageTextures(a.textures, a.texture_max_side, &err);
    if (!t) throw CommandError("--textures: " + err);
    textures = *t;
    a.view.num_image_textures = static_cast<int>(textures->size());
  }
  namespace fs = std::filesystem;
  fs::create_directories(fs::path(a.out) / "images");
  std::ofstream pairs(fs::path(a.out) / "pairs_with_gt.txt");
  std::ofstream meta(fs::path(a.out) / "metadata.jsonl");
  if (!pairs || !meta) throw CommandError("cannot write into " + a.out);
  pairs << fmt::format(
               "# uafusion synth --pairs {} --seed {} --preset {} --motion {} --width {} --height "
               "{}\n",
               a.pairs, a.seed, a.preset, a.motion, a.view.width, a.view.height)
        << "# img0 img1 rot0 rot1 K0[9] K1[9] T_0to1[16] ; X_cam1 = T_0to1 X_cam0\n";
  RenderOptions ro;
  ro.supersample = a.supersample;
  ro.num_threads = a.threads;
  ro.blur_sigma = a.blur;
  ProgressBar bar(a.pairs, "synth", !a.quiet);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < a.pairs; ++i) {
    const uint64_t pair_seed = MixHash(a.seed * 1000003ULL + i);
    const ScenePreset preset = presets[MixHash(pair_seed + 1) % presets.size()];
    const CameraMotion motion = motions[MixHash(pair_seed + 2) % motions.size()];
    SyntheticViewPair p = MakeViewPair(preset, motion, pair_seed, a.view);
    if (textures) p.scene.SetImageTextures(textures);
    const Camera& cam = p.camera;
    const Eigen::Matrix3d R = p.R1 * p.R0.transpose();
    const Eigen::Vector3d t = p.t1 - R * p.t0;
    std::string names[2];
    std::pair<double, double> shares;
    for (int v = 0; v < 2; ++v) {
      // Per-view photometric change: exposure and sensor noise.
      ro.exposure = 0.9 + 0.2 * HashUnit(MixHash(pair_seed + 10 + v));
      ro.noise_seed = MixHash(pair_seed + 20 + v);
      const RenderedView view =
          p.scene.Render(v ? p.R1 : p.R0, v ? p.t1 : p.t0, cam, a.view.width, a.view.height, ro);
      names[v] = fmt::format("images/pair{:05d}_{}.png", i, v);
      if (!cv::imwrite((fs::path(a.out) / names[v]).string(), view.image))
        throw CommandError("cannot write " + names[v]);
      if (!a.no_depth)
        WriteDepth((fs::path(a.out) / fmt::format("images/pair{:05d}_{}_depth", i, v)).string(),
                   view.depth, a.depth_format);
      if (v == 0) shares = SurfaceShares(p.scene, view.surface);
    }
    pairs << names[0] << " " << names[1] << " 0 0";
    for (int k = 0; k < 2; ++k)
      pairs << fmt::format(" {:.10g} 0 {:.10g} 0 {:.10g} {:.10g} 0 0 1", cam.fx, cam.cx, cam.fy,
                           cam.cy);
    for (int r = 0; r < 3; ++r)
      pairs << fmt::format(" {:.12g} {:.12g} {:.12g} {:.12g}", R(r, 0), R(r, 1), R(r, 2), t[r]);
    pairs << " 0 0 0 1\n";
    meta << nlohmann::json{{"pair", i},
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
    bar.Advance();
  }
  bar.Finish();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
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
