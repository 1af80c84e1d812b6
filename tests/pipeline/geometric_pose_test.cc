#include "uafusion/pipeline/geometric_pose.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "uafusion/data/synthetic_two_view.h"
#include "uafusion/eval/pose_metrics.h"

namespace uafusion {
namespace {

SyntheticTwoViewOptions Standard(uint64_t seed) {
  SyntheticTwoViewOptions o;
  o.num_points = 500;
  o.outlier_ratio = 0.25;
  o.noise_px = 1.0;
  o.seed = seed;
  return o;
}

TEST(GeometricPose, RecoversKnownPoseFromNoisyMatchesWithOutliers) {
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const SyntheticTwoView p = MakeSyntheticTwoView(Standard(seed));
    const auto r = EstimateGeometricPose(p.matches, p.camera0, p.camera1, GeometricPoseOptions{});
    ASSERT_TRUE(r.ok()) << r.message;
    const PoseErrors e = ComputePoseErrors(r.pose, p.cam1_from_cam0);
    EXPECT_LT(e.rot_deg, 0.5) << "seed " << seed;
    EXPECT_LT(e.trans_deg, 2.0) << "seed " << seed;
    int tp = 0, fp = 0;
    for (size_t i = 0; i < r.inlier_mask.size(); ++i) {
      tp += r.inlier_mask[i] && p.is_inlier[i];
      fp += r.inlier_mask[i] && !p.is_inlier[i];
    }
    EXPECT_GT(tp, 0.95 * 375);  // 3 sigma keeps ~99% of the true inliers
    EXPECT_LT(fp, 15);          // uniform outliers near an epipolar line slip in
    EXPECT_EQ(r.num_inliers, tp + fp);
    EXPECT_EQ(static_cast<int>(r.points.size()), r.num_inliers);
    EXPECT_NEAR(r.inlier_sigma_px, 1.0, 0.15);
    EXPECT_TRUE(r.uncertainty.valid);
    EXPECT_TRUE((r.uncertainty.inverse_variances.array() > 0).all());
    EXPECT_TRUE(r.ba_report.converged);
  }
}

TEST(GeometricPose, MedianErrorWithinOneAndAHalfTimesTheFloorAndCalibrated) {
  // A smaller version of bench/accuracy_bench (200 problems there).
  std::vector<double> rot, trans, floor_rot, floor_trans, nees;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    const SyntheticTwoView p = MakeSyntheticTwoView(Standard(seed));
    const auto r = EstimateGeometricPose(p.matches, p.camera0, p.camera1, GeometricPoseOptions{});
    ASSERT_TRUE(r.ok()) << r.message;
    const PoseErrors e = ComputePoseErrors(r.pose, p.cam1_from_cam0);
    rot.push_back(e.rot_deg);
    trans.push_back(e.trans_deg);
    const PoseVector d = ThetaDifference(ThetaFromPose(p.cam1_from_cam0), r.theta);
    nees.push_back(d.dot(r.uncertainty.information * d));
    std::vector<Eigen::Vector3d> pts;
    for (size_t i = 0; i < p.points.size(); ++i)
      if (p.is_inlier[i]) pts.push_back(p.points[i] / p.t_metric.norm());
    const auto ba = RefineTwoView(p.matches.Select(p.is_inlier), p.camera0, p.camera1,
                                  ThetaFromPose(p.cam1_from_cam0), pts, TwoViewBAOptions{});
    const PoseErrors f = ComputePoseErrors(PoseFromTheta(ba.theta), p.cam1_from_cam0);
    floor_rot.push_back(f.rot_deg);
    floor_trans.push_back(f.trans_deg);
  }
  EXPECT_LT(Median(rot), 1.5 * Median(floor_rot));
  EXPECT_LT(Median(trans), 1.5 * Median(floor_trans));
  // Median NEES of a 5-dof chi-square is 4.35.
  EXPECT_GT(Median(nees), 2.5);
  EXPECT_LT(Median(nees), 10.0);
}

TEST(GeometricPose, TooFewMatches) {
  Correspondences m;
  for (int i = 0; i < 4; ++i) m.Add({1.0 * i, 2.0}, {1.0 * i, 3.0});
  const Camera c{500, 500, 320, 240};
  const auto r = EstimateGeometricPose(m, c, c, GeometricPoseOptions{});
  EXPECT_EQ(r.status, GeometricStatus::kTooFewMatches);
  EXPECT_FALSE(r.message.empty());
}

TEST(GeometricPose, PureOutliersGiveNoConfidentPose) {
  SyntheticTwoViewOptions o = Standard(5);
  o.outlier_ratio = 0.98;
  const SyntheticTwoView p = MakeSyntheticTwoView(o);
  const auto r = EstimateGeometricPose(p.matches, p.camera0, p.camera1, GeometricPoseOptions{});
  // Either it fails, or what it returns is flagged or very uncertain: never a silent wrong pose.
  if (r.ok()) {
    const PoseErrors e = ComputePoseErrors(r.pose, p.cam1_from_cam0);
    if (e.rot_deg > 5.0) {
      EXPECT_LT(r.num_inliers, 30) << "a wrong pose with many inliers";
    }
  } else {
    EXPECT_FALSE(r.message.empty());
  }
}

// A BA stopped by its iteration cap (Ceres' NO_CONVERGENCE) gives its last iterate with its
// sigma, as Ceres' IsSolutionUsable says; with unconverged_ba_fails the pair fails as before.
TEST(GeometricPose, BaIterationCapGivesTheLastIterateUnlessToldToFail) {
  const SyntheticTwoView p = MakeSyntheticTwoView(Standard(2));
  GeometricPoseOptions o;
  o.ba.max_iterations = 1;
  o.ba.function_tolerance = 1e-16;
  o.ba.parameter_tolerance = 1e-16;
  o.ba.gradient_tolerance = 1e-16;
  o.reselect_iterations = 0;
  const auto usable = EstimateGeometricPose(p.matches, p.camera0, p.camera1, o);
  ASSERT_TRUE(usable.ok()) << usable.message;
  EXPECT_FALSE(usable.ba_report.converged);
  EXPECT_EQ(usable.ba_report.termination, "NO_CONVERGENCE");
  EXPECT_LT(usable.ba_report.final_cost, usable.ba_report.initial_cost);
  EXPECT_TRUE(usable.uncertainty.valid);
  const PoseErrors e = ComputePoseErrors(usable.pose, p.cam1_from_cam0);
  EXPECT_LT(e.rot_deg, 1.0);
  EXPECT_LT(e.trans_deg, 5.0);
  o.unconverged_ba_fails = true;
  const auto r = EstimateGeometricPose(p.matches, p.camera0, p.camera1, o);
  EXPECT_EQ(r.status, GeometricStatus::kBaNotConverged);
  EXPECT_NE(r.message.find("did not converge"), std::string::npos);
}

// Random matches give RANSAC a consensus of 8 or more, and without the a-contrario test the
// pipeline turns some of them into a pose; with it (the default) none, and the message says why.
TEST(GeometricPose, AConsensusThatChanceExplainsIsNotAPose) {
  int poses_without_test = 0, chance_failures = 0;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    SyntheticTwoViewOptions so;
    so.num_points = 40;
    so.outlier_ratio = 0.99;  // every match random
    so.seed = seed;
    const SyntheticTwoView p = MakeSyntheticTwoView(so);
    GeometricPoseOptions o;
    o.ransac.method = RansacMethod::kLoRansac;  // it searches hardest, so reaches the test most
    const auto r = EstimateGeometricPose(p.matches, p.camera0, p.camera1, o);
    EXPECT_FALSE(r.ok()) << "seed " << seed << ": a pose from random matches";
    if (r.message.find("to tell from chance") != std::string::npos) {
      ++chance_failures;
      EXPECT_EQ(r.status, GeometricStatus::kTooFewInliers);
      EXPECT_GE(r.log10_nfa, 0.0);
    }
    o.max_log10_nfa = 1e9;
    poses_without_test += EstimateGeometricPose(p.matches, p.camera0, p.camera1, o).ok();
  }
  std::printf("random matches: %d poses without the test, %d failures it caught\n",
              poses_without_test, chance_failures);
  EXPECT_GE(poses_without_test, 1);  // the case this test is for (seeds 0-9, deterministic)
  EXPECT_EQ(chance_failures, poses_without_test);
}

// A stricter threshold than the textbook NFA < 1 (scripts/nfa_threshold.py fits one on labelled
// pairs; real wrong matches are not uniform): a few true inliers among many random matches give
// consensus sets between the two, and it fails exactly those at or above it, saying so, and
// changes no pose it keeps.
TEST(GeometricPose, AStricterThresholdFailsAConsensusWhoseNfaIsNotBelowIt) {
  GeometricPoseOptions strict;
  strict.max_log10_nfa = GeometricPoseOptions::kStrictLog10Nfa;  // -4, as the message says
  int between = 0, kept = 0;
  for (uint64_t seed = 0; seed < 12; ++seed) {
    SyntheticTwoViewOptions so;
    so.num_points = 40;
    so.outlier_ratio = 0.6;  // 16 true inliers
    so.seed = seed;
    const SyntheticTwoView p = MakeSyntheticTwoView(so);
    GeometricPoseOptions off;
    off.max_log10_nfa = GeometricPoseOptions::kNoSignificanceTest;
    const auto untested = EstimateGeometricPose(p.matches, p.camera0, p.camera1, off);
    if (!untested.ok()) continue;
    const auto r = EstimateGeometricPose(p.matches, p.camera0, p.camera1, strict);
    EXPECT_EQ(r.log10_nfa, untested.log10_nfa) << "seed " << seed;
    if (untested.log10_nfa < strict.max_log10_nfa) {
      ++kept;
      ASSERT_TRUE(r.ok()) << "seed " << seed << ": " << r.message;
      EXPECT_EQ(r.theta, untested.theta) << "seed " << seed;
      continue;
    }
    between += untested.log10_nfa < 0.0;
    EXPECT_EQ(r.status, GeometricStatus::kTooFewInliers) << "seed " << seed;
    EXPECT_NE(r.message.find("need below 10^-4"), std::string::npos) << r.message;
  }
  std::printf("16 inliers among 40 matches: %d poses kept, %d failed with 10^-4 <= NFA < 1\n", kept,
              between);
  EXPECT_GE(between, 1);  // the case this test is for (seeds 0-11, deterministic)
  EXPECT_GE(kept, 1);
}

// A pose the data do fix passes, and its significance is reported.
TEST(GeometricPose, ASignificantConsensusKeepsItsPose) {
  SyntheticTwoViewOptions so;
  so.num_points = 60;
  so.outlier_ratio = 0.5;
  const SyntheticTwoView p = MakeSyntheticTwoView(so);
  GeometricPoseOptions o;
  const auto on = EstimateGeometricPose(p.matches, p.camera0, p.camera1, o);
  ASSERT_TRUE(on.ok()) << on.message;
  EXPECT_LT(on.log10_nfa, -5.0);
  o.max_log10_nfa = 1e9;
  const auto off = EstimateGeometricPose(p.matches, p.camera0, p.camera1, o);
  ASSERT_TRUE(off.ok());
  EXPECT_EQ(on.theta, off.theta);  // the test changes no pose it keeps
  EXPECT_THROW(
      [] {
        GeometricPoseOptions bad;
        bad.max_log10_nfa = std::nan("");
        bad.Check();
      }(),
      std::invalid_argument);
}

// Near-pure rotations, where the points drift off to infinity and the BA often ends at its cap:
// every pair gives a pose with its sigma, and its rotation is right (the translation's direction
// is barely observable; the sigma correction is what widens its sigma, docs/results.md).
// Both RANSACs: from MAGSAC++'s start some of these BAs end at the cap (from lo-ransac's, none).
TEST(GeometricPose, NearPureRotationsGiveAPoseWithTheirRotation) {
  int capped = 0;
  for (const RansacMethod method : {RansacMethod::kLoRansac, RansacMethod::kUsacMagsac}) {
    for (uint64_t seed = 0; seed < 12; ++seed) {
      SyntheticTwoViewOptions so = Standard(200 + seed);
      so.motion = SyntheticMotion::kRotationOnly;
      so.min_depth = 150.0;  // baselines of the rendered sets' near-pure rotations
      so.max_depth = 400.0;
      const SyntheticTwoView p = MakeSyntheticTwoView(so);
      GeometricPoseOptions o;
      o.ransac.method = method;
      const auto r = EstimateGeometricPose(p.matches, p.camera0, p.camera1, o);
      const std::string at = ToString(method) + ", seed " + std::to_string(seed);
      ASSERT_TRUE(r.ok()) << at << ": " << r.message;
      capped += !r.ba_report.converged;
      EXPECT_LT(ComputePoseErrors(r.pose, p.cam1_from_cam0).rot_deg, 0.5) << at;
      EXPECT_TRUE(r.uncertainty.valid) << at;
      o.unconverged_ba_fails = true;
      const auto strict = EstimateGeometricPose(p.matches, p.camera0, p.camera1, o);
      EXPECT_EQ(strict.ok(), r.ba_report.converged) << at;
    }
  }
  std::printf("%d of 2 x 12 near-pure rotations ended at the BA's iteration cap\n", capped);
  EXPECT_GE(capped, 1);  // the case this test is for (seed 200 + k, deterministic)
}

TEST(GeometricPose, ConfigurationFlagsPlanarAndLowParallax) {
  SyntheticTwoViewOptions o = Standard(1);
  o.planar_fraction = 1.0;
  const SyntheticTwoView planar = MakeSyntheticTwoView(o);
  const auto rp =
      EstimateGeometricPose(planar.matches, planar.camera0, planar.camera1, GeometricPoseOptions{});
  ASSERT_TRUE(rp.ok());
  EXPECT_GT(rp.h_ratio, 0.8);
  EXPECT_EQ(rp.configuration, TwoViewConfiguration::kPlanar);
  o = Standard(1);
  const SyntheticTwoView general = MakeSyntheticTwoView(o);
  const auto rg = EstimateGeometricPose(general.matches, general.camera0, general.camera1,
                                        GeometricPoseOptions{});
  ASSERT_TRUE(rg.ok());
  EXPECT_EQ(rg.configuration, TwoViewConfiguration::kGeneral);
  o.motion = SyntheticMotion::kRotationOnly;
  const SyntheticTwoView rot = MakeSyntheticTwoView(o);
  const auto rr =
      EstimateGeometricPose(rot.matches, rot.camera0, rot.camera1, GeometricPoseOptions{});
  ASSERT_TRUE(rr.ok()) << rr.message;
  EXPECT_EQ(rr.configuration, TwoViewConfiguration::kLowParallax);
  // Far less translation information (the first-order J^T J still overstates it here: the
  // points' depths fit the noise; see the NEES per motion in the README).
  EXPECT_LT(
      rr.uncertainty.inverse_variances[kAlpha] + rr.uncertainty.inverse_variances[kBeta],
      0.2 * (rg.uncertainty.inverse_variances[kAlpha] + rg.uncertainty.inverse_variances[kBeta]));
}

// Mean NEES (first-order sigma, no correction) and the share of problems fitted with the plane
// model, over seeded scenes whose points all lie on one plane.
struct PlanarRun {
  double nees_mean = 0.0;
  double plane_share = 0.0;
  double rot_median_deg = 0.0;
};
PlanarRun RunPlanar(bool planar_model, int problems) {
  GeometricPoseOptions opt;
  opt.planar_model = planar_model;
  PlanarRun run;
  std::vector<double> rot;
  for (int k = 0; k < problems; ++k) {
    SyntheticTwoViewOptions o = Standard(500 + k);
    o.planar_fraction = 1.0;
    const SyntheticTwoView p = MakeSyntheticTwoView(o);
    const auto r = EstimateGeometricPose(p.matches, p.camera0, p.camera1, opt);
    if (!r.ok()) continue;
    const PoseVector e = ThetaDifference(ThetaFromPose(p.cam1_from_cam0), r.theta);
    run.nees_mean += e.dot(r.uncertainty.information * e) / problems;
    run.plane_share += (r.planar_model_taken ? 1.0 : 0.0) / problems;
    rot.push_back(ComputePoseErrors(r.pose, p.cam1_from_cam0).rot_deg);
  }
  std::nth_element(rot.begin(), rot.begin() + rot.size() / 2, rot.end());
  run.rot_median_deg = rot[rot.size() / 2];
  return run;
}

TEST(GeometricPose, ThePlaneModelMakesPlanarScenesHonestAndMoreAccurate) {
  const PlanarRun plane = RunPlanar(true, 24);
  const PlanarRun free_point = RunPlanar(false, 24);
  EXPECT_GE(plane.plane_share, 0.8);
  EXPECT_EQ(free_point.plane_share, 0.0);
  // The point-noise benchmark's target (< 50), and what the free-point BA gives (thousands).
  EXPECT_LT(plane.nees_mean, 50.0);
  EXPECT_GT(free_point.nees_mean, 50.0);
  EXPECT_LT(plane.rot_median_deg, free_point.rot_median_deg);
}

TEST(GeometricPose, ThePlaneModelsFitsOnMoreThreadsGiveTheSameResult) {
  int planar = 0;
  for (int k = 0; k < 12; ++k) {
    SyntheticTwoViewOptions o = Standard(700 + k);
    o.planar_fraction = 1.0;
    const SyntheticTwoView p = MakeSyntheticTwoView(o);
    GeometricPoseOptions threaded;
    threaded.num_threads = 3;
    const auto a = EstimateGeometricPose(p.matches, p.camera0, p.camera1, GeometricPoseOptions{});
    const auto b = EstimateGeometricPose(p.matches, p.camera0, p.camera1, threaded);
    ASSERT_EQ(a.ok(), b.ok()) << "seed " << 700 + k;
    if (!a.ok()) continue;
    planar += a.planar_model_taken;
    EXPECT_EQ(a.planar_model_taken, b.planar_model_taken);
    EXPECT_EQ(a.theta, b.theta) << "seed " << 700 + k;  // bit for bit
    EXPECT_EQ(a.uncertainty.inverse_variances, b.uncertainty.inverse_variances);
    ASSERT_EQ(a.minima.size(), b.minima.size());
    for (size_t j = 0; j < a.minima.size(); ++j) EXPECT_EQ(a.minima[j].theta, b.minima[j].theta);
  }
  EXPECT_GE(planar, 8);  // the plane model ran, so its fits were spread
  GeometricPoseOptions none;
  none.num_threads = 0;
  EXPECT_THROW(none.Check(), std::invalid_argument);
}

TEST(GeometricPose, APlanesLikelyMinimaAreReportedWithTheirWeightsAndSpanTheTruth) {
  int with_twin = 0, truth_is_a_minimum = 0;
  for (int k = 0; k < 24; ++k) {
    SyntheticTwoViewOptions o = Standard(500 + k);
    o.planar_fraction = 1.0;
    const SyntheticTwoView p = MakeSyntheticTwoView(o);
    const auto r = EstimateGeometricPose(p.matches, p.camera0, p.camera1, GeometricPoseOptions{});
    if (!r.ok() || r.minima.empty()) continue;
    ++with_twin;
    ASSERT_TRUE(r.planar_model_taken);
    ASSERT_GE(r.minima.size(), 2u);
    EXPECT_EQ(r.minima[0].theta, r.theta);
    double w = 0.0, ws = 0.0, best_error = 180.0;
    for (const WeightedMinimum& m : r.minima) {
      w += m.weight;
      ws += m.selection_weight;
      best_error =
          std::min(best_error, ComputePoseErrors(PoseFromTheta(m.theta), p.cam1_from_cam0).rot_deg);
    }
    EXPECT_NEAR(w, 1.0, 1e-12);
    EXPECT_NEAR(ws, 1.0, 1e-12);
    truth_is_a_minimum += best_error < 1.0;
    // The reported sigma is the mixture's second moment about the reported minimum.
    const PoseVector mixture = MixtureCovarianceAbout(r.minima, 0).diagonal();
    for (int j = 0; j < kNumPoseParams; ++j)
      EXPECT_NEAR(r.uncertainty.inverse_variances[j] * mixture[j], 1.0, 1e-9);
  }
  // Every point on the plane: the twin fits alike on most problems, and one of the two is right.
  EXPECT_GE(with_twin, 12);
  EXPECT_EQ(truth_is_a_minimum, with_twin);
}

TEST(GeometricPose, GeneralScenesAndNearPureRotationsKeepTheFreePointModel) {
  for (uint64_t seed = 0; seed < 5; ++seed) {
    SyntheticTwoViewOptions o = Standard(seed);
    o.planar_fraction = 0.5;  // a dominant plane, and half the points off it
    const SyntheticTwoView p = MakeSyntheticTwoView(o);
    const auto r = EstimateGeometricPose(p.matches, p.camera0, p.camera1, GeometricPoseOptions{});
    ASSERT_TRUE(r.ok());
    EXPECT_FALSE(r.planar_model_taken) << "seed " << seed;
    // A near-pure rotation also fits one homography, but it is not a plane.
    o = Standard(seed);
    o.motion = SyntheticMotion::kRotationOnly;
    const SyntheticTwoView rot = MakeSyntheticTwoView(o);
    const auto rr =
        EstimateGeometricPose(rot.matches, rot.camera0, rot.camera1, GeometricPoseOptions{});
    if (rr.ok()) {
      EXPECT_FALSE(rr.planar_model_taken) << "rotation, seed " << seed;
    }
  }
}

// Few inliers (12 to 20 of 40 matches, 1 px noise): RANSAC's 1 px keeps only part of them.
SyntheticTwoViewOptions FewInliers(uint64_t seed) {
  SyntheticTwoViewOptions o = Standard(seed);
  o.num_points = 30 + static_cast<int>(seed % 11);
  o.outlier_ratio = 0.5;
  return o;
}

TEST(GeometricPose, ReselectionNeverTurnsASucceededRoundIntoAFailure) {
  // Few inliers in general, planar and far (low-parallax) scenes: a later round may end with too
  // few inliers or a BA at its iteration cap (with MAGSAC++, seeds 53, 130, 164, 194 and 197).
  int lost_on = 0, lost_off = 0;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    SyntheticTwoViewOptions o = FewInliers(seed);
    if (seed % 3 == 1) o.planar_fraction = 1.0;
    if (seed % 3 == 2) o.min_depth = 40.0, o.max_depth = 120.0;
    const SyntheticTwoView p = MakeSyntheticTwoView(o);
    GeometricPoseOptions on, off;
    on.keep_last_valid_round = true;
    off.keep_last_valid_round = false;
    on.unconverged_ba_fails = off.unconverged_ba_fails = true;  // a capped BA loses the pair
    const auto a = EstimateGeometricPose(p.matches, p.camera0, p.camera1, on);
    const auto b = EstimateGeometricPose(p.matches, p.camera0, p.camera1, off);
    lost_on += !a.ok() && a.status != GeometricStatus::kRansacFailed;
    lost_off += !b.ok() && b.status != GeometricStatus::kRansacFailed;
    if (a.ok() && b.ok()) {
      EXPECT_EQ(a.theta, b.theta) << "seed " << seed;
    }
  }
  EXPECT_LE(lost_on + 4, lost_off);
}

// General, partly planar, planar, few-inlier, far and near-pure-rotation scenes: what the two
// comparisons below run on.
std::vector<SyntheticTwoView> MixedScenes() {
  std::vector<SyntheticTwoView> out;
  for (uint64_t k = 0; k < 8; ++k) {
    SyntheticTwoViewOptions general = Standard(k), plane = Standard(500 + k), few = FewInliers(k),
                            far = Standard(100 + k), rotation = Standard(200 + k);
    general.planar_fraction = k % 2 ? 0.5 : 0.0;
    plane.planar_fraction = 1.0;
    few.planar_fraction = k % 2 ? 1.0 : 0.0;
    far.min_depth = 40.0;
    far.max_depth = 120.0;
    rotation.motion = SyntheticMotion::kRotationOnly;
    for (const SyntheticTwoViewOptions& o : {general, plane, few, far, rotation})
      out.push_back(MakeSyntheticTwoView(o));
  }
  return out;
}

// The planar test before re-selection draws at most planar_test_iterations homography samples,
// not the 500 of the final h_ratio: it decides the same, so no pose moves.
TEST(GeometricPose, TheCappedPlanarTestChangesNoPose) {
  GeometricPoseOptions capped, full;
  full.planar_test_iterations = 500;
  int planar_taken = 0;
  for (const SyntheticTwoView& p : MixedScenes()) {
    const auto a = EstimateGeometricPose(p.matches, p.camera0, p.camera1, capped);
    const auto b = EstimateGeometricPose(p.matches, p.camera0, p.camera1, full);
    ASSERT_EQ(a.status, b.status);
    EXPECT_EQ(a.theta, b.theta);
    EXPECT_EQ(a.inlier_mask, b.inlier_mask);
    EXPECT_EQ(a.h_ratio, b.h_ratio);
    planar_taken += a.planar_model_taken;
  }
  EXPECT_GE(planar_taken, 6);  // the planar path ran
}

// The whole pipeline with the project's BA solver and with Ceres': the same pairs succeed, and
// away from low parallax with the same inliers and the same pose to well below any noise. With
// low parallax the translation is barely observable, so the two stop at different points of a
// flat valley (both within the function tolerance), and re-selection may then keep other
// borderline matches: a few such pairs may differ, by what their sigma allows.
TEST(GeometricPose, BothBaSolversGiveTheSamePoses) {
  GeometricPoseOptions ours, ceres;
  ceres.ba.solver = BaSolver::kCeres;
  int compared = 0, low_parallax = 0, low_parallax_differ = 0;
  for (const SyntheticTwoView& p : MixedScenes()) {
    const auto a = EstimateGeometricPose(p.matches, p.camera0, p.camera1, ours);
    const auto b = EstimateGeometricPose(p.matches, p.camera0, p.camera1, ceres);
    ASSERT_EQ(a.status, b.status) << a.message << " / " << b.message;
    if (!a.ok()) continue;
    // The plane model's BA (refine/planar_two_view_ba.h) is Ceres' in both.
    EXPECT_EQ(a.ba_report.solver, a.planar_model_taken ? "ceres" : "schur_lm");
    EXPECT_EQ(b.ba_report.solver, "ceres");
    const PoseErrors gap = ComputePoseErrors(a.pose, b.pose);
    const bool same = a.num_inliers == b.num_inliers && gap.rot_deg < 1e-4 && gap.trans_deg < 1e-3;
    if (a.configuration == TwoViewConfiguration::kLowParallax) {
      ++low_parallax;
      low_parallax_differ += !same;
      continue;
    }
    ++compared;
    EXPECT_TRUE(same) << "inliers " << a.num_inliers << " / " << b.num_inliers << ", R "
                      << gap.rot_deg << " deg, t " << gap.trans_deg << " deg apart";
    EXPECT_NEAR(a.uncertainty.inverse_variances.maxCoeff(),
                b.uncertainty.inverse_variances.maxCoeff(),
                1e-4 * b.uncertainty.inverse_variances.maxCoeff());
  }
  EXPECT_GE(compared, 20);
  EXPECT_GE(low_parallax, 8) << low_parallax_differ;
  EXPECT_LE(low_parallax_differ, low_parallax / 6) << low_parallax;
}

TEST(GeometricPose, InvalidOptionsThrow) {
  GeometricPoseOptions o;
  o.min_inliers = 3;
  EXPECT_THROW(o.Check(), std::invalid_argument);
  Correspondences m;
  EXPECT_THROW(
      EstimateGeometricPose(m, Camera{-1, 1, 0, 0}, Camera{1, 1, 0, 0}, GeometricPoseOptions{}),
      std::invalid_argument);
}

}  // namespace
}  // namespace uafusion
