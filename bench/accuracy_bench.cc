// Accuracy and calibration of the geometric solver against the floor, on seeded synthetic
// problems (default: n = 500, 1 px noise, 25% outliers, 200 problems).
//
//   floor        BA on the true inlier set (started from the truth): the best any inlier
//                selection can do
//   opencv       OpenCV findEssentialMat (RANSAC, 1 px) + recoverPose, no refinement
//   opencv+ba    BA on OpenCV's 1 px inliers
//   ours         EstimateGeometricPose with the given options (the product's defaults)
//
// NEES = e^T S e over the 5 pose parameters (e = estimate - truth, S = the information); its
// expected value is 5 for an honest uncertainty.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <map>

#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/eval/pose_metrics.h"
#include "uafusion/geometry/triangulation.h"
#include "uafusion/io/sigma_correction_file.h"
#include "uafusion/pipeline/geometric_pose.h"
#include "uafusion/util/statistics.h"
#include "uafusion/util/timer.h"

using namespace uafusion;

namespace {

struct Stats {
  std::vector<double> rot, trans, nees, inliers, ms;
  int failures = 0;
};

std::vector<Eigen::Vector3d> Triangulate(const Correspondences& m, const Camera& c0,
                                         const Camera& c1, const RelativePose& pose,
                                         std::vector<bool>* mask) {
  std::vector<Eigen::Vector3d> pts;
  for (size_t i = 0; i < m.size(); ++i) {
    if (!(*mask)[i]) continue;
    auto X = TriangulatePoint(pose, c0.Normalize(m.x0[i]), c1.Normalize(m.x1[i]));
    if (!X)
      (*mask)[i] = false;
    else
      pts.push_back(X->X);
  }
  return pts;
}

void Add(Stats* s, const RelativePose& est, const RelativePose& gt, const PoseMatrix* info,
         int inliers, double ms) {
  const PoseErrors e = ComputePoseErrors(est, gt);
  s->rot.push_back(e.rot_deg);
  s->trans.push_back(e.trans_deg);
  s->inliers.push_back(inliers);
  s->ms.push_back(ms);
  if (info) {
    const PoseVector d = ThetaDifference(ThetaFromPose(gt), ThetaFromPose(est));
    s->nees.push_back(d.dot(*info * d));
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"uafusion accuracy benchmark"};
  SyntheticTwoViewOptions so;
  int problems = 200;
  uint64_t seed = 0;
  std::string ransac = "lo-ransac";
  double threshold = -1;
  int reselect = -1;
  app.add_option("--problems", problems, "Number of seeded problems")->capture_default_str();
  app.add_option("--points", so.num_points, "Correspondences per problem")->capture_default_str();
  app.add_option("--noise", so.noise_px, "Pixel noise sigma")->capture_default_str();
  app.add_option("--outliers", so.outlier_ratio, "Outlier ratio")->capture_default_str();
  app.add_option("--seed", seed, "First seed")->capture_default_str();
  std::string motion = "general";
  app.add_option("--motion", motion, "general | forward | sideways | rotation")
      ->capture_default_str();
  app.add_option("--planar", so.planar_fraction, "Share of the points on one plane")
      ->capture_default_str();
  app.add_option("--ransac", ransac, "ransac | lmeds | usac | magsac | usac-accurate | lo-ransac")
      ->capture_default_str();
  app.add_option("--threshold", threshold, "RANSAC threshold px (default: the product's)");
  app.add_option("--reselect", reselect, "Re-selection rounds (default: the product's)");
  bool planar_model = true;
  app.add_option(
         "--planar-model", planar_model,
         "Fit the plane model where GRIC prefers it (1, the product's default) or never (0)")
      ->capture_default_str();
  std::string correction;
  app.add_option("--sigma-correction", correction,
                 "A fit-sigma file applied to ours (default: none, the first-order sigma)");
  CLI11_PARSE(app, argc, argv);

  const std::map<std::string, SyntheticMotion> motions = {
      {"general", SyntheticMotion::kGeneral},
      {"forward", SyntheticMotion::kForward},
      {"sideways", SyntheticMotion::kSideways},
      {"rotation", SyntheticMotion::kRotationOnly}};
  if (!motions.count(motion)) {
    std::fprintf(stderr, "unknown --motion %s\n", motion.c_str());
    return 2;
  }
  so.motion = motions.at(motion);
  GeometricPoseOptions ours;
  ours.ransac.method = *RansacMethodFromString(ransac);
  if (threshold > 0) ours.ransac.threshold_px = threshold;
  if (reselect >= 0) ours.reselect_iterations = reselect;
  ours.planar_model = planar_model;
  if (!correction.empty()) {
    std::string err;
    const auto c = LoadSigmaCorrection(correction, &err);
    if (!c) {
      std::fprintf(stderr, "%s\n", err.c_str());
      return 2;
    }
    ours.sigma_correction = *c;
    const std::string mismatch = SigmaCorrectionRansacMismatch(*c, ours.ransac.method);
    if (!mismatch.empty()) std::fprintf(stderr, "note: %s\n", mismatch.c_str());
  }
  const EssentialRansacOptions cvopt = OpenCvDefaultRansacOptions();
  PoseUncertaintyOptions unscaled;
  unscaled.scale_by_residual_variance = false;

  std::map<std::string, Stats> st;
  Stats unscaled_ours, first_order_ours;
  int plane_model = 0;  // problems where ours took the plane model
  std::vector<double> parallax_snr;  // ours, per solved problem
  for (int k = 0; k < problems; ++k) {
    so.seed = seed + k;
    const SyntheticTwoView p = MakeSyntheticTwoView(so);
    const RelativePose& gt = p.cam1_from_cam0;
    // floor
    {
      std::vector<Eigen::Vector3d> pts;
      for (size_t i = 0; i < p.points.size(); ++i)
        if (p.is_inlier[i]) pts.push_back(p.points[i] / p.t_metric.norm());
      const Correspondences in = p.matches.Select(p.is_inlier);
      const auto ba =
          RefineTwoView(in, p.camera0, p.camera1, ThetaFromPose(gt), pts, TwoViewBAOptions{});
      const auto u =
          ComputePoseUncertainty(in, p.camera0, p.camera1, ba.theta, ba.points, unscaled);
      Add(&st["floor"], PoseFromTheta(ba.theta), gt, &u.information, static_cast<int>(in.size()),
          ba.report.time_ms);
    }
    // opencv and opencv + ba
    {
      const Timer timer;
      const auto cv = EstimateEssentialRansac(p.matches, p.camera0, p.camera1, cvopt);
      const double ms = timer.ElapsedMs();
      if (!cv.success) {
        st["opencv"].failures++;
        st["opencv+ba"].failures++;
      } else {
        Add(&st["opencv"], cv.pose, gt, nullptr, cv.num_inliers, ms);
        std::vector<bool> mask = cv.inlier_mask;
        auto pts = Triangulate(p.matches, p.camera0, p.camera1, cv.pose, &mask);
        const Correspondences in = p.matches.Select(mask);
        const auto ba = RefineTwoView(in, p.camera0, p.camera1, ThetaFromPose(cv.pose), pts,
                                      TwoViewBAOptions{});
        const auto u =
            ComputePoseUncertainty(in, p.camera0, p.camera1, ba.theta, ba.points, unscaled);
        Add(&st["opencv+ba"], PoseFromTheta(ba.theta), gt, &u.information,
            static_cast<int>(in.size()), ms + ba.report.time_ms);
      }
    }
    // ours
    {
      const Timer timer;
      const auto r = EstimateGeometricPose(p.matches, p.camera0, p.camera1, ours);
      const double ms = timer.ElapsedMs();
      if (!r.ok()) {
        st["ours"].failures++;
      } else {
        Add(&st["ours"], r.pose, gt, &r.uncertainty.information, r.num_inliers, ms);
        plane_model += r.planar_model_taken;
        parallax_snr.push_back(r.parallax_snr);
        const auto u = ComputePoseUncertainty(p.matches.Select(r.inlier_mask), p.camera0, p.camera1,
                                              r.theta, r.points, unscaled);
        Add(&unscaled_ours, r.pose, gt, &u.information, r.num_inliers, ms);
        const PoseMatrix first =
            r.sigma_scale.asDiagonal() * r.uncertainty.information * r.sigma_scale.asDiagonal();
        Add(&first_order_ours, r.pose, gt, &first, r.num_inliers, ms);
      }
    }
  }
  std::printf(
      "%d problems, n = %d, noise %.2f px, outliers %.0f%%, motion %s, planar %.2f, seeds "
      "%llu..%llu; ours: %s, %.2f px, %d re-selection rounds\n",
      problems, so.num_points, so.noise_px, 100 * so.outlier_ratio, motion.c_str(),
      so.planar_fraction, (unsigned long long)seed, (unsigned long long)(seed + problems - 1),
      ransac.c_str(), ours.ransac.threshold_px, ours.reselect_iterations);
  std::printf("%-10s %5s %10s %10s %10s %10s %9s %11s %11s %8s\n", "method", "fail", "R_median",
              "t_median", "R_mean", "t_mean", "inliers", "NEES_median", "NEES_mean", "ms_mean");
  const double floor_r = Median(st["floor"].rot), floor_t = Median(st["floor"].trans);
  for (const char* m : {"floor", "opencv", "opencv+ba", "ours"}) {
    const Stats& s = st[m];
    std::printf("%-10s %5d %10.4f %10.4f %10.4f %10.4f %9.1f %11.2f %11.2f %8.2f\n", m, s.failures,
                Median(s.rot), Median(s.trans), Mean(s.rot), Mean(s.trans), Mean(s.inliers),
                Median(s.nees), Mean(s.nees), Mean(s.ms));
  }
  std::printf("ours / floor (median): rotation %.2fx, translation %.2fx (target <= 1.5x)\n",
              Median(st["ours"].rot) / floor_r, Median(st["ours"].trans) / floor_t);
  std::printf(
      "ours NEES%s: mean %.2f, median %.2f (target mean in [2.5, 10], expected 5)\n",
      correction.empty() ? " with the residual-variance scaling" : " with the sigma correction",
      Mean(st["ours"].nees), Median(st["ours"].nees));
  if (!correction.empty())
    std::printf("ours NEES first order (scaled, no correction): mean %.2f, median %.2f\n",
                Mean(first_order_ours.nees), Median(first_order_ours.nees));
  std::printf("ours took the plane model on %d of %d problems (GRIC; --planar-model 0: never)\n",
              plane_model, problems);
  std::printf(
      "ours parallax SNR rho (median parallax / noise angle, the sigma floor's): median "
      "%.1f\n",
      parallax_snr.empty() ? 0.0 : Median(parallax_snr));
  std::printf("ours NEES unscaled (the paper's J^T J):       mean %.2f, median %.2f\n",
              Mean(unscaled_ours.nees), Median(unscaled_ours.nees));
  return 0;
}
