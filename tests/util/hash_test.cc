#include "uafusion/util/hash.h"

#include <gtest/gtest.h>

#include <set>

#include "uafusion/util/random.h"

namespace uafusion {
namespace {

TEST(Hash, SplitMixFinalizerValuesAndUnitRange) {
  // splitmix64's first output for state 0 (the reference implementation's published value).
  EXPECT_EQ(MixHash(0), 0xe220a8397b1dcdafULL);
  std::set<uint64_t> seen;
  for (uint64_t i = 0; i < 1000; ++i) {
    seen.insert(MixHash(i));
    const double u = HashUnit(MixHash(i));
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
  EXPECT_EQ(seen.size(), 1000u);
  EXPECT_LT(HashUnit(~uint64_t(0)), 1.0);
}

TEST(Random, SeededDrawsRepeatAndDirectionsAreUnit) {
  std::mt19937_64 a(7), b(7);
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector3d u = RandomUnitVector(a);
    EXPECT_TRUE(u.isApprox(RandomUnitVector(b)));
    EXPECT_NEAR(u.norm(), 1.0, 1e-12);
    const double x = Uniform(a, 2.0, 3.0);
    EXPECT_EQ(x, Uniform(b, 2.0, 3.0));
    EXPECT_GE(x, 2.0);
    EXPECT_LT(x, 3.0);
  }
}

}  // namespace
}  // namespace uafusion
