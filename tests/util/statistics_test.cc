#include "uafusion/util/statistics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace uafusion {
namespace {

TEST(Statistics, EmptyInputIsNaNForEveryStatistic) {
  EXPECT_TRUE(std::isnan(Mean({})));
  EXPECT_TRUE(std::isnan(Median({})));
  EXPECT_TRUE(std::isnan(MedianHigh({})));
}

TEST(Statistics, OddAndEvenSizes) {
  EXPECT_DOUBLE_EQ(Mean({1, 2, 6}), 3.0);
  EXPECT_DOUBLE_EQ(Median({5, 1, 3}), 3.0);
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 2.5);  // the mean of the two middle ones
  EXPECT_DOUBLE_EQ(MedianHigh({5, 1, 3}), 3.0);
  EXPECT_DOUBLE_EQ(MedianHigh({4, 1, 3, 2}), 3.0);  // the upper middle one: a sample
  EXPECT_DOUBLE_EQ(Median({7}), 7.0);
  EXPECT_DOUBLE_EQ(MedianHigh({7}), 7.0);
}

// Reference values from the tables (R's qchisq / pchisq).
TEST(Statistics, ChiSquareQuantilesMatchTheTables) {
  EXPECT_NEAR(ChiSquareQuantile(0.95, 1), 3.841459, 1e-6);
  EXPECT_NEAR(ChiSquareQuantile(0.99, 1), 6.634897, 1e-6);
  EXPECT_NEAR(ChiSquareQuantile(0.95, 2), 5.991465, 1e-6);
  EXPECT_NEAR(ChiSquareQuantile(0.99, 5), 15.086272, 1e-6);
  EXPECT_NEAR(ChiSquareQuantile(0.5, 5), 4.351460, 1e-6);
  EXPECT_NEAR(ChiSquareQuantile(0.999, 6), 22.457744, 1e-6);
  EXPECT_NEAR(ChiSquareCdf(1.0, 1), 0.682689, 1e-6);  // the 1-sigma share of a Gaussian
  EXPECT_NEAR(ChiSquareCdf(7.0, 3), 0.928102, 1e-6);
  EXPECT_DOUBLE_EQ(ChiSquareCdf(0.0, 4), 0.0);
}

TEST(Statistics, ChiSquareRejectsBadArguments) {
  EXPECT_THROW(ChiSquareCdf(1.0, 0), std::invalid_argument);
  EXPECT_THROW(ChiSquareCdf(-1.0, 2), std::invalid_argument);
  EXPECT_THROW(ChiSquareQuantile(1.0, 5), std::invalid_argument);
  EXPECT_THROW(ChiSquareQuantile(0.5, 65), std::invalid_argument);
}

}  // namespace
}  // namespace uafusion
