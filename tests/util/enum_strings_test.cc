#include "uafusion/util/enum_strings.h"

#include <gtest/gtest.h>

namespace uafusion {
namespace {

enum class Colour { kRed, kGreen, kBlue };
constexpr EnumTable<Colour, 3> kColourNames = {
    {{Colour::kRed, "red"}, {Colour::kGreen, "green"}, {Colour::kBlue, "blue"}}};

TEST(EnumStrings, RoundTripsEveryValue) {
  for (const auto& [value, name] : kColourNames) {
    EXPECT_EQ(EnumToString(kColourNames, value), name);
    EXPECT_EQ(EnumFromString(kColourNames, name), value);
  }
}

TEST(EnumStrings, UnknownNamesAndValues) {
  EXPECT_FALSE(EnumFromString(kColourNames, "Red").has_value());
  EXPECT_FALSE(EnumFromString(kColourNames, "").has_value());
  EXPECT_EQ(EnumToString(kColourNames, static_cast<Colour>(7)), "?");
  EXPECT_EQ(EnumNames(kColourNames), "red, green, blue");
  EXPECT_EQ(EnumNames(kColourNames, "|"), "red|green|blue");
}

}  // namespace
}  // namespace uafusion
