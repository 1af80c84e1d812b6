#include "uafusion/util/json_number.h"

#include <gtest/gtest.h>

#include <cstdint>

namespace uafusion {
namespace {

// nlohmann's get<int>() of 1e300 is a float-to-int cast out of range (undefined behaviour); the
// configs, checkpoints and calibration records read their integers through JsonInteger instead.
TEST(JsonNumber, IntegersInRangeOnly) {
  using nlohmann::json;
  EXPECT_EQ(JsonInteger<int>(json(42), "f"), 42);
  EXPECT_EQ(JsonInteger<int>(json(-7), "f"), -7);
  EXPECT_EQ(JsonInteger<int>(json(12.0), "f"), 12);  // a float with an integral value
  EXPECT_EQ(JsonInteger<uint64_t>(json(18446744073709551615ull), "f"), 18446744073709551615ull);
  EXPECT_EQ(JsonInteger<int64_t>(json(-9223372036854775807ll - 1), "f"),
            -9223372036854775807ll - 1);
  for (const json& bad : {json(1e300), json(-1e300), json(2.5), json(2147483648ll), json("3"),
                          json(nullptr), json(true), json::parse("[1]")})
    EXPECT_THROW(JsonInteger<int>(bad, "f"), std::invalid_argument) << bad.dump();
  EXPECT_THROW(JsonInteger<uint64_t>(json(-1), "f"), std::invalid_argument);
  EXPECT_THROW(JsonInteger<uint64_t>(json(1.8446744073709552e19), "f"), std::invalid_argument);
  try {
    JsonInteger<int>(json(1e300), "epochs");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("epochs: not an integer in range"), std::string::npos);
  }
  const json object = {{"n", 3}};
  EXPECT_EQ(JsonInteger<int>(object, "n", 0), 3);
  EXPECT_EQ(JsonInteger<int>(object, "missing", 9), 9);
}

}  // namespace
}  // namespace uafusion
