#include "uafusion/fusion/corrected_fusion.h"

#include <gtest/gtest.h>

namespace uafusion {
namespace {

TEST(CorrectedFusion, FollowsTheVarianceOfTheWeightedMean) {
  PoseVector lg, ld, w, s, lf;
  lg << 100, 100, 100, 100, 0;  // roll: geometry failed
  ld << 25, 25, 25, 25, 25;
  w << 0.8, 1.0, 0.0, 0.8, 0.0;  // Bayes, gate kept geometry, network alone, Bayes, failed
  s << 2.0, 3.0, 5.0, 1.0, 1.0;
  lf << 125, 100, 25, 125, 25;
  const PoseVector out = CorrectedFusedInverseVariance(lg, s, ld, w, lf);
  EXPECT_NEAR(out[0], 1.0 / (0.64 * 4.0 / 100 + 0.04 / 25), 1e-9);  // sigma_g doubled
  EXPECT_NEAR(out[1], 100.0 / 9.0, 1e-9);                           // geometry's, corrected
  EXPECT_NEAR(out[2], 25.0, 1e-12);                                 // the network's alone
  EXPECT_EQ(out[3], 125.0);  // no correction: the fusion's own
  EXPECT_EQ(out[4], 25.0);
  // With s = 1 the formula is Bayes' fusion: 1 / (lambda_g + lambda_d).
  PoseVector tiny = PoseVector::Constant(1.0 + 1e-12);
  const PoseVector bayes = CorrectedFusedInverseVariance(lg, tiny, ld, w, lf);
  EXPECT_NEAR(bayes[0], 125.0, 1e-6);
}

}  // namespace
}  // namespace uafusion
