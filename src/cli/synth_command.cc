// uafusion synth --out DIR [--pairs N] [--seed S]: renders seeded room scenes (image pairs,
// depth and a SuperGlue pairs file with ground truth). Same seed, same bytes.
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "commands.h"
#include "progress_bar.h"
#include "uafusion/data/scene_renderer.h"

namespace uafusion::cli {

namespace {

struct SynthArgs {
  std::string out;
  int pairs = 4;
  uint64_t seed = 0;
  int width = 640, height = 480;
  double fov_deg = 60.0;
  double baseline = 0.3;
  double max_rotation_deg = 10.0;
  int supersample = 2;
  bool quiet = false;
  bool no_depth = false;
};

Eigen::Matrix3d RandomRotation(std::mt19937_64& rng, double max_deg) {
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0, 1);
  const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
  return Eigen::AngleAxisd(u(rng) * max_deg * M_PI / 180.0, axis).toRotationMatrix();
}

void WriteDepth(const std::string& path, const cv::Mat& depth) {
  cv::Mat mm;
  depth.convertTo(mm, CV_16U, 1000.0);  // 16-bit PNG in millimetres, 0 = no depth
  cv::imwrite(path, mm);
}

int Run(const SynthArgs& a) {
  if (a.pairs < 1) throw CommandError("--pairs must be >= 1");
  if (a.width < 32 || a.height < 32) throw CommandError("--width/--height must be >= 32");
  if (!(a.fov_deg > 1 && a.fov_deg < 170)) throw CommandError("--fov must be in (1, 170) degrees");
  namespace fs = std::filesystem;
  fs::create_directories(fs::path(a.out) / "images");
  std::ofstream pairs(fs::path(a.out) / "pairs_with_gt.txt");
  std::ofstream meta(fs::path(a.out) / "metadata.jsonl");
  if (!pairs || !meta) throw CommandError("cannot write into " + a.out);
  pairs << "# uafusion synth --pairs " << a.pairs << " --seed " << a.seed << " --width " << a.width
        << " --height " << a.height
        << "\n# img0 img1 rot0 rot1 K0[9] K1[9] T_0to1[16] ; X_cam1 = T_0to1 X_cam0\n";
  const double f = 0.5 * a.width / std::tan(0.5 * a.fov_deg * M_PI / 180.0);
  const Camera cam{f, f, 0.5 * (a.width - 1), 0.5 * (a.height - 1)};
  RenderOptions ro;
  ro.supersample = a.supersample;
  ProgressBar bar(a.pairs, "synth", !a.quiet);
  for (int i = 0; i < a.pairs; ++i) {
    std::mt19937_64 rng(a.seed * 1000003ULL + i);
    std::uniform_real_distribution<double> u(-1, 1);
    const SceneRenderer scene = SceneRenderer::Room(a.seed * 7919ULL + i);
    // Camera 0 in the back half of the room looking roughly along +z (world y is down).
    const Eigen::Vector3d c0(1.2 * u(rng), 0.3 * u(rng), -2.0 + 0.4 * u(rng));
    const Eigen::Matrix3d world_from_cam0 =
        (Eigen::AngleAxisd(0.4 * u(rng), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(0.15 * u(rng), Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    std::normal_distribution<double> g;
    const Eigen::Vector3d dir = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector3d c1 = c0 + a.baseline * (world_from_cam0 * dir);
    const Eigen::Matrix3d world_from_cam1 =
        world_from_cam0 * RandomRotation(rng, a.max_rotation_deg);
    const Eigen::Matrix3d R0 = world_from_cam0.transpose(), R1 = world_from_cam1.transpose();
    const Eigen::Vector3d t0 = -R0 * c0, t1 = -R1 * c1;
    const Eigen::Matrix3d R = R1 * R0.transpose();
    const Eigen::Vector3d t = t1 - R * t0;
    std::string names[2];
    for (int v = 0; v < 2; ++v) {
      ro.exposure = 1.0 + 0.1 * u(rng);
      ro.noise_seed = rng();
      const RenderedView view = scene.Render(v ? R1 : R0, v ? t1 : t0, cam, a.width, a.height, ro);
      names[v] = fmt::format("images/pair{:04d}_{}.png", i, v);
      if (!cv::imwrite((fs::path(a.out) / names[v]).string(), view.image))
        throw CommandError("cannot write " + names[v]);
      if (!a.no_depth)
        WriteDepth((fs::path(a.out) / fmt::format("images/pair{:04d}_{}_depth.png", i, v)).string(),
                   view.depth);
    }
    pairs << names[0] << " " << names[1] << " 0 0";
    for (int k = 0; k < 2; ++k)
      pairs << fmt::format(" {:.10g} 0 {:.10g} 0 {:.10g} {:.10g} 0 0 1", cam.fx, cam.cx, cam.fy,
                           cam.cy);
    for (int r = 0; r < 3; ++r)
      pairs << fmt::format(" {:.12g} {:.12g} {:.12g} {:.12g}", R(r, 0), R(r, 1), R(r, 2), t[r]);
    pairs << " 0 0 0 1\n";
    meta << fmt::format(
        "{{\"pair\": {}, \"preset\": \"indoor\", \"motion\": \"general\", \"baseline\": {:.6g}, "
        "\"rotation_deg\": {:.6g}}}\n",
        i, t.norm(), Eigen::AngleAxisd(R).angle() * 180.0 / M_PI);
    bar.Advance();
  }
  bar.Finish();
  std::cout << fmt::format("wrote {} pairs to {}\n", a.pairs, a.out);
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
  sub->add_option("--width", args->width, "Image width")->capture_default_str();
  sub->add_option("--height", args->height, "Image height")->capture_default_str();
  sub->add_option("--fov", args->fov_deg, "Horizontal field of view, degrees")
      ->capture_default_str();
  sub->add_option("--baseline", args->baseline, "Camera baseline, room units (metres)")
      ->capture_default_str();
  sub->add_option("--max-rotation", args->max_rotation_deg, "Largest relative rotation, degrees")
      ->capture_default_str();
  sub->add_option("--supersample", args->supersample, "Samples per pixel side")
      ->capture_default_str();
  sub->add_flag("--no-depth", args->no_depth, "Do not write the depth maps");
  sub->add_flag("--quiet", args->quiet, "No progress bar");
  sub->callback([args, exit_code] { *exit_code = Run(*args); });
}

}  // namespace uafusion::cli
