#include "uafusion/eval/pose_metrics.h"

#include <gtest/gtest.h>

namespace uafusion {
namespace {

TEST(PoseMetrics, AucMatchesSuperGluesPoseAuc) {
  // By hand: errors {1, 3, 30}, n = 3. Recall curve (0,0) (1,1/3) (3,2/3), flat to t.
  // t = 5: [0.5 * 1/3 * 1 + 0.5 * (1/3 + 2/3) * 2 + 2/3 * 2] / 5 = (1/6 + 1 + 4/3) / 5 = 0.5
  const auto auc = PoseAuc({3.0, 30.0, 1.0}, {5.0, 10.0, 20.0});
  EXPECT_NEAR(auc[0], 50.0, 1e-12);
  EXPECT_NEAR(auc[1], 100.0 * (1.0 / 6 + 1 + 7 * 2.0 / 3) / 10, 1e-12);
  // All failures.
  EXPECT_NEAR(PoseAuc({180, 180}, {5})[0], 0.0, 1e-12);
  // All perfect.
  EXPECT_NEAR(PoseAuc({0, 0}, {5})[0], 100.0, 1e-12);
}

TEST(PoseMetrics, TranslationErrorIsSignFolded) {
  RelativePose a, b;
  b.t = -a.t;
  EXPECT_NEAR(ComputePoseErrors(a, b).trans_deg, 0.0, 1e-12);
  RelativePose c;
  c.t = Eigen::Vector3d(1, 0, 1).normalized();
  EXPECT_NEAR(ComputePoseErrors(c, a).trans_deg, 45.0, 1e-12);
  RelativePose z;
  z.t.setZero();
  EXPECT_TRUE(std::isnan(ComputePoseErrors(a, z).trans_deg));
}

TEST(PoseMetrics, SummaryCountsFailuresAsErrors) {
  std::vector<PoseErrors> e = {{1.0, 2.0}, {3.0, 4.0}, {180.0, 180.0}};
  const ErrorSummary s = SummarizeErrors(e, 1);
  EXPECT_EQ(s.pairs, 3);
  EXPECT_EQ(s.failures, 1);
  EXPECT_NEAR(s.rot_err_mean, 184.0 / 3, 1e-12);
  EXPECT_NEAR(s.rot_err_median, 3.0, 1e-12);
  EXPECT_NEAR(s.trans_err_median, 4.0, 1e-12);
  EXPECT_GT(s.auc20, s.auc5);
  EXPECT_LT(s.auc20, 100.0 * 2 / 3 + 1e-9);
}

}  // namespace
}  // namespace uafusion
