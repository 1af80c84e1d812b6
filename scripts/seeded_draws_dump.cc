// Prints a hash of every seeded generator's output, bit for bit, per case: RandomUnitVector,
// MakeSyntheticTwoView and RedrawNoise (4 motions x 3 planar shares x 30 seeds),
// DrawCorrespondenceSample (6 option sets x 150 seeds) and MakeViewPair (every preset and motion,
// 4 seeds, both views rendered at 48 x 36). scripts/seeded_draws.sh builds it with GCC and with
// clang and compares; kept so that a change to a generator can be checked to move no number.
#include <cstdio>
#include <exception>

#include "seeded_hash.h"
#include "uafusion/data/correspondence_generator.h"
#include "uafusion/data/scene_presets.h"
#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/util/random.h"

using namespace uafusion;

namespace {

void DumpUnitVectors() {
  SeededHash h;
  std::mt19937_64 rng(7);
  for (int k = 0; k < 1000; ++k) h.AddAll(RandomUnitVector(rng));
  std::printf("unit %016lx\n", h.h);
}

void AddSyntheticTwoView(const SyntheticTwoViewOptions& o, SeededHash* h) {
  try {
    const SyntheticTwoView p = MakeSyntheticTwoView(o);
    h->AddAll(p.cam1_from_cam0.R);
    h->AddAll(p.cam1_from_cam0.t);
    h->AddAll(p.t_metric);
    for (size_t k = 0; k < p.matches.size(); ++k) {
      h->AddAll(p.matches.x0[k]);
      h->AddAll(p.matches.x1[k]);
      h->AddAll(p.points[k]);
      h->Add(p.is_inlier[k]);
    }
    const Correspondences c = RedrawNoise(p, 0.7, o.seed + 100);
    for (size_t k = 0; k < c.size(); ++k) {
      h->AddAll(c.x0[k]);
      h->AddAll(c.x1[k]);
    }
  } catch (const std::exception&) {
    h->Add(-1);  // the views did not overlap: the same seed must fail the same way
  }
}

void DumpSyntheticTwoViews() {
  for (int motion = 0; motion < 4; ++motion) {
    for (double planar : {0.0, 0.5, 1.0}) {
      SeededHash h;
      for (uint64_t seed = 0; seed < 30; ++seed) {
        SyntheticTwoViewOptions o;
        o.seed = seed;
        o.num_points = 200;
        o.outlier_ratio = 0.3;
        o.planar_fraction = planar;
        o.motion = static_cast<SyntheticMotion>(motion);
        AddSyntheticTwoView(o, &h);
      }
      std::printf("synthetic motion %d planar %.1f %016lx\n", motion, planar, h.h);
    }
  }
}

void AddCorrespondenceSample(const CorrespondenceSample& s, SeededHash* h) {
  for (double x : {double(s.motion), s.fov0_deg, s.fov1_deg, s.planar_share, s.noise_px,
                   s.outlier_ratio, double(s.num_matches), double(s.drawn_matches),
                   double(s.geometry_draws), s.near_depth, s.far_depth})
    h->Add(x);
  for (const Camera& c : {s.camera0, s.camera1})
    for (double x : {c.fx, c.fy, c.cx, c.cy}) h->Add(x);
  for (int x : {s.width0, s.height0, s.width1, s.height1}) h->Add(x);
  h->AddAll(s.cam1_from_cam0.R);
  h->AddAll(s.cam1_from_cam0.t);
  h->AddAll(s.t_metric);
  for (size_t k = 0; k < s.matches.size(); ++k) {
    h->AddAll(s.matches.x0[k]);
    h->AddAll(s.matches.x1[k]);
    h->Add(s.is_inlier[k]);
    h->Add(s.point_noise_px[k]);
    h->AddAll(s.points[k]);
  }
}

void DumpCorrespondenceSamples() {
  for (int variant = 0; variant < 6; ++variant) {
    CorrespondenceSceneOptions o;  // variants 3 to 5: the defaults, other seeds
    if (variant == 1) o.planar_scene_probability = 0.6;
    if (variant == 2) {
      o.general_scene_probability = 0.8;
      o.planar_scene_probability = 0.1;
    }
    SeededHash h;
    for (uint64_t seed = 0; seed < 150; ++seed)
      AddCorrespondenceSample(DrawCorrespondenceSample(o, seed * 7919 + variant), &h);
    std::printf("correspondence variant %d %016lx\n", variant, h.h);
  }
}

void AddViewPair(const SyntheticViewPair& p, int width, int height, SeededHash* h) {
  for (const Eigen::Matrix3d& R : {p.R0, p.R1}) h->AddAll(R);
  for (const Eigen::Vector3d& t : {p.t0, p.t1}) h->AddAll(t);
  for (double x : {p.baseline, p.rotation_deg, p.camera.fx, p.camera.cx}) h->Add(x);
  RenderOptions ro;
  ro.supersample = 1;
  for (int view = 0; view < 2; ++view) {
    const RenderedView r =
        p.scene.Render(view ? p.R1 : p.R0, view ? p.t1 : p.t0, p.camera, width, height, ro);
    for (int y = 0; y < r.image.rows; ++y) {
      for (int x = 0; x < r.image.cols; ++x) {
        const cv::Vec3b px = r.image.at<cv::Vec3b>(y, x);
        h->Add(px[0] + 256 * px[1] + 65536 * px[2]);
        h->Add(r.depth.at<float>(y, x));
        h->Add(r.surface.at<int>(y, x));
      }
    }
  }
}

void DumpViewPairs() {
  ViewPairOptions o;
  o.width = 48;
  o.height = 36;
  for (int preset = 0; preset < 4; ++preset) {
    for (int motion = 0; motion < 4; ++motion) {
      SeededHash h;
      for (uint64_t seed = 0; seed < 4; ++seed) {
        const SyntheticViewPair p = MakeViewPair(static_cast<ScenePreset>(preset),
                                                 static_cast<CameraMotion>(motion), seed, o);
        AddViewPair(p, o.width, o.height, &h);
      }
      std::printf("viewpair preset %d motion %d %016lx\n", preset, motion, h.h);
    }
  }
}

}  // namespace

int main() {
  DumpUnitVectors();
  DumpSyntheticTwoViews();
  DumpCorrespondenceSamples();
  DumpViewPairs();
}
