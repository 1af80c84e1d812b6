#include "uafusion/data/sigma_fit_problems.h"

#include <gtest/gtest.h>

namespace uafusion {
namespace {

SigmaFitProblemOptions Small(int threads) {
  SigmaFitProblemOptions o;
  o.count = 24;
  o.seed = 11;
  o.num_threads = threads;
  o.scene.min_matches = 100;  // fast, and most succeed
  o.scene.max_matches = 300;
  return o;
}

TEST(SigmaFitProblems, DeterministicWhateverTheThreads) {
  const auto a = SolveSigmaFitProblems(Small(1)), b = SolveSigmaFitProblems(Small(2));
  ASSERT_EQ(a.size(), 24u);
  ASSERT_EQ(b.size(), 24u);
  int ok = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].seed, CorrespondenceSampleSeed(11, static_cast<int64_t>(i)));
    EXPECT_EQ(a[i].seed, b[i].seed);
    EXPECT_EQ(a[i].ok, b[i].ok);
    EXPECT_EQ(a[i].error, b[i].error);
    ok += a[i].ok;
  }
  EXPECT_GT(ok, 12);
  // A correction in the options is ignored: the problems carry the first-order sigma.
  SigmaFitProblemOptions corrected = Small(2);
  corrected.geometric.sigma_correction.weights.col(0).setConstant(2.0);
  const auto c = SolveSigmaFitProblems(corrected);
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].ok) {
      EXPECT_EQ(a[i].information, c[i].information);
    }
}

// The report's NEES follows the correction exactly: sigma doubled divides it by 4, except on
// the plane model's problems, whose sigma the correction leaves alone.
TEST(SigmaFitProblems, CoverageReportFollowsTheCorrection) {
  const auto problems = SolveSigmaFitProblems(Small(2));
  SigmaCorrection doubled;
  doubled.weights.col(0).setConstant(std::log(4.0));
  const nlohmann::json before = SigmaCoverageReport(problems, SigmaCorrection());
  int ok = 0, plane = 0;
  std::vector<SigmaFitProblem> free_point;
  for (const auto& p : problems) {
    ok += p.ok;
    plane += p.ok && p.plane_model;
    if (p.ok && !p.plane_model) free_point.push_back(p);
  }
  EXPECT_EQ(before["all"]["problems"].get<int>(), ok);
  EXPECT_EQ(before["plane_model"]["problems"].get<int>(), plane);
  EXPECT_EQ(before["general"]["problems"].get<int>() + before["planar"]["problems"].get<int>() +
                before["low_parallax"]["problems"].get<int>(),
            ok);
  const nlohmann::json b = SigmaCoverageReport(free_point, SigmaCorrection());
  const nlohmann::json a = SigmaCoverageReport(free_point, doubled);
  EXPECT_NEAR(a["all"]["nees_mean"].get<double>(), b["all"]["nees_mean"].get<double>() / 4.0,
              1e-9 * b["all"]["nees_mean"].get<double>());
  for (int k = 0; k < kNumPoseParams; ++k) {
    EXPECT_GE(a["all"]["parameters"][k]["within_1"].get<double>(),
              b["all"]["parameters"][k]["within_1"].get<double>());
    const double m = b["all"]["parameters"][k]["median_z2"].get<double>();
    EXPECT_NEAR(a["all"]["parameters"][k]["median_z2"].get<double>(), m / 4.0, 1e-9 * m);
  }
  const nlohmann::json after = SigmaCoverageReport(problems, doubled);
  EXPECT_EQ(after["plane_model"]["nees_mean"], before["plane_model"]["nees_mean"]);
  // The samples' z^2 are the errors over the first-order sigma, of the free-point problems.
  const std::vector<SigmaSample> s = SigmaSamplesOf(problems, 3);
  EXPECT_EQ(static_cast<int>(s.size()), ok - plane);
}

}  // namespace
}  // namespace uafusion
