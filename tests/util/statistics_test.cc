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

}  // namespace
}  // namespace uafusion
