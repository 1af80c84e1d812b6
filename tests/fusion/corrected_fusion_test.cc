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
  const PoseVector ones = PoseVector::Ones();
  const PoseVector out = CorrectedFusedInverseVariance(lg, s, ld, ones, w, lf);
  EXPECT_NEAR(out[0], 1.0 / (0.64 * 4.0 / 100 + 0.04 / 25), 1e-9);  // sigma_g doubled
  EXPECT_NEAR(out[1], 100.0 / 9.0, 1e-9);                           // geometry's, corrected
  EXPECT_NEAR(out[2], 25.0, 1e-12);                                 // the network's alone
  EXPECT_EQ(out[3], 125.0);  // no correction: the fusion's own
  EXPECT_EQ(out[4], 25.0);
  // With s = 1 the formula is Bayes' fusion: 1 / (lambda_g + lambda_d).
  PoseVector tiny = PoseVector::Constant(1.0 + 1e-12);
  const PoseVector bayes = CorrectedFusedInverseVariance(lg, tiny, ld, ones, w, lf);
  EXPECT_NEAR(bayes[0], 125.0, 1e-6);
}

// A calibration of the network's sigma enters the same variance: (1 - w)^2 c^2 / lambda_d.
TEST(CorrectedFusion, TheNetworksScaleEntersWhereTheNetworkHasWeight) {
  PoseVector lg, ld, w, lf;
  lg << 100, 100, 100, 100, 0;
  ld << 25, 25, 25, 25, 25;
  w << 0.8, 1.0, 0.0, 0.8, 0.0;
  lf << 125, 100, 25, 125, 25;
  const PoseVector ones = PoseVector::Ones(), four = PoseVector::Constant(4.0);
  const PoseVector out = CorrectedFusedInverseVariance(lg, ones, ld, four, w, lf);
  EXPECT_NEAR(out[0], 1.0 / (0.64 / 100 + 0.04 * 16.0 / 25), 1e-9);
  EXPECT_NEAR(out[1], 100.0, 1e-9);         // the gate kept geometry: no network in it
  EXPECT_NEAR(out[2], 25.0 / 16.0, 1e-12);  // the network alone: its calibrated variance
  EXPECT_NEAR(out[4], 25.0 / 16.0, 1e-12);  // geometry failed: the same
}

}  // namespace
}  // namespace uafusion
