// Few-inlier stress test of the geometric stage: seeded problems with 8 to 40 inliers, 30 to 70%
// outliers, a third of them planar and a quarter at low parallax (far scenes), 1 px noise. On the
// same matches it compares the final pose with the RANSAC pose it started from, and with plain
// OpenCV (findEssentialMat RANSAC 1 px + recoverPose, its defaults).
//
//   few_inlier_bench [--problems 500] [--seed 0] [--ransac magsac|lo-ransac]
//                    [--keep-last-valid-round]
//
// Prints the share of problems whose final pose is worse than its own RANSAC pose by more than
// 1 deg (rotation or translation direction), and the mean errors of ours against OpenCV's, with a
// failure counted as 180 deg for both.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <map>
#include <random>

#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/eval/pose_metrics.h"
#include "uafusion/pipeline/geometric_pose.h"
#include "uafusion/util/statistics.h"

using namespace uafusion;

namespace {

// The problem of one seed: its inlier count, outlier share and configuration drawn from it.
SyntheticTwoViewOptions DrawProblem(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> inliers(8, 40);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  SyntheticTwoViewOptions o;
  const int n_in = inliers(rng);
  o.outlier_ratio = 0.3 + 0.4 * u(rng);
  o.num_points = static_cast<int>(std::lround(n_in / (1.0 - o.outlier_ratio)));
  o.planar_fraction = u(rng) < 1.0 / 3.0 ? 1.0 : 0.0;
  if (u(rng) < 0.25) {  // low parallax: the scene 10-20x farther than the baseline's usual
    o.min_depth = 40.0;
    o.max_depth = 120.0;
  }
  const SyntheticMotion motions[] = {SyntheticMotion::kGeneral, SyntheticMotion::kForward,
                                     SyntheticMotion::kSideways};
  o.motion = motions[static_cast<int>(3 * u(rng)) % 3];
  o.seed = seed;
  return o;
}

struct Errors {
  double R = 180.0, t = 180.0;
};

Errors ErrorsOf(bool ok, const RelativePose& estimate, const RelativePose& truth) {
  if (!ok) return {};
  const PoseErrors e = ComputePoseErrors(estimate, truth);
  return {e.rot_deg, std::isnan(e.trans_deg) ? 180.0 : e.trans_deg};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Few-inlier stress test of the geometric stage"};
  int problems = 500;
  uint64_t seed = 0;
  std::string ransac = "lo-ransac";
  app.add_option("--problems", problems, "Seeded problems")->capture_default_str();
  app.add_option("--seed", seed, "First seed")->capture_default_str();
  app.add_option("--ransac", ransac, "Our RANSAC method (magsac, lo-ransac, ...)")
      ->capture_default_str();
  GeometricPoseOptions ours;
  app.add_flag("--keep-last-valid-round", ours.keep_last_valid_round,
               "A re-selection that fails gives back its last valid round");
  app.add_option("--max-log10-nfa", ours.max_log10_nfa,
                 "The a-contrario test of the final consensus (1e9: off)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const auto method = RansacMethodFromString(ransac);
  if (!method) {
    std::fprintf(stderr, "few_inlier_bench: unknown --ransac '%s'\n", ransac.c_str());
    return 2;
  }
  ours.ransac.method = *method;
  const EssentialRansacOptions cv = OpenCvDefaultRansacOptions();
  std::vector<double> R_ours, t_ours, R_ransac, t_ransac, R_cv, t_cv;
  int worse = 0, fail_ours = 0, fail_cv = 0, ransac_ok = 0, failed_after_ransac = 0;
  std::map<std::string, int> statuses;
  std::vector<double> R_chance, t_chance;  // the poses the a-contrario test failed, without it
  for (int k = 0; k < problems; ++k) {
    const SyntheticTwoView p = MakeSyntheticTwoView(DrawProblem(seed + k));
    const GeometricPoseResult g = EstimateGeometricPose(p.matches, p.camera0, p.camera1, ours);
    const EssentialRansacResult c = EstimateEssentialRansac(p.matches, p.camera0, p.camera1, cv);
    const Errors e = ErrorsOf(g.ok(), g.pose, p.cam1_from_cam0);
    const bool had_ransac =
        g.status != GeometricStatus::kRansacFailed && g.status != GeometricStatus::kTooFewMatches;
    const Errors r = ErrorsOf(had_ransac, g.ransac_pose, p.cam1_from_cam0);
    const Errors o = ErrorsOf(c.success, c.pose, p.cam1_from_cam0);
    if (had_ransac) {
      ++ransac_ok;
      worse += e.R > r.R + 1.0 || e.t > r.t + 1.0;  // a failure after RANSAC counts as worse
      failed_after_ransac += !g.ok();
    }
    if (!g.ok()) ++statuses[ToString(g.status)];
    if (!g.ok() && g.log10_nfa >= ours.max_log10_nfa) {  // NaN where it did not run
      GeometricPoseOptions off = ours;
      off.max_log10_nfa = GeometricPoseOptions::kNoSignificanceTest;
      const GeometricPoseResult w = EstimateGeometricPose(p.matches, p.camera0, p.camera1, off);
      const Errors ew = ErrorsOf(w.ok(), w.pose, p.cam1_from_cam0);
      R_chance.push_back(ew.R), t_chance.push_back(ew.t);
    }
    fail_ours += !g.ok();
    fail_cv += !c.success;
    R_ours.push_back(e.R), t_ours.push_back(e.t);
    R_ransac.push_back(r.R), t_ransac.push_back(r.t);
    R_cv.push_back(o.R), t_cv.push_back(o.t);
  }
  std::printf("%d problems (seeds %lu..%lu), 8-40 inliers, 30-70%% outliers; ours: %s%s\n",
              problems, static_cast<unsigned long>(seed),
              static_cast<unsigned long>(seed + problems - 1), ransac.c_str(),
              ours.keep_last_valid_round ? ", keep last valid round" : "");
  std::printf("method              fail   R_mean   t_mean   R_median   t_median\n");
  const auto row = [](const char* name, int fail, const std::vector<double>& R,
                      const std::vector<double>& t) {
    std::printf("%-18s %5d %8.2f %8.2f %10.2f %10.2f\n", name, fail, Mean(R), Mean(t), Median(R),
                Median(t));
  };
  row("ours (final)", fail_ours, R_ours, t_ours);
  row("ours (RANSAC pose)", problems - ransac_ok, R_ransac, t_ransac);
  row("opencv", fail_cv, R_cv, t_cv);
  std::printf(
      "final worse than its RANSAC pose by > 1 deg: %d of %d (%.1f%%; target <= 1%%); mean R ours "
      "/ OpenCV %.2fx (target <= 1)\n",
      worse, ransac_ok, 100.0 * worse / std::max(1, ransac_ok), Mean(R_ours) / Mean(R_cv));
  std::printf("of those, failures after a RANSAC pose: %d; failures by status:",
              failed_after_ransac);
  for (const auto& [status, count] : statuses) std::printf(" %s %d", status.c_str(), count);
  std::printf("\n");
  int near = 0;
  for (size_t i = 0; i < R_chance.size(); ++i) near += R_chance[i] < 5.0 && t_chance[i] < 10.0;
  std::printf(
      "the a-contrario test (log10 NFA < %g) failed %zu poses; without it they are R / t median "
      "%.2f / %.2f deg, %d of them within 5 deg / 10 deg\n",
      ours.max_log10_nfa, R_chance.size(), Median(R_chance), Median(t_chance), near);
  return 0;
}
