#include "uafusion/util/parse_number.h"

#include <gtest/gtest.h>

namespace uafusion {
namespace {

TEST(ParseNumber, AcceptsWholeFiniteNumbersOnly) {
  double v = 0;
  EXPECT_TRUE(ParseDouble("1.5", &v));
  EXPECT_DOUBLE_EQ(v, 1.5);
  EXPECT_TRUE(ParseDouble("-2e3", &v));
  EXPECT_DOUBLE_EQ(v, -2000.0);
  for (const char* bad : {"", "1.5x", "x", "nan", "inf", "1e999", " "})
    EXPECT_FALSE(ParseDouble(bad, &v)) << bad;
}

}  // namespace
}  // namespace uafusion
