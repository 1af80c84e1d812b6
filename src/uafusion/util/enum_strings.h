// Enum <-> string tables: one table per enum, written next to the enum, replaces the ToString
// switch and the Parse if-chain. The strings are the names used in JSON, configs and flags.
//
//   inline constexpr EnumTable<Colour, 2> kColourNames = {{{Colour::kRed, "red"},
//                                                          {Colour::kBlue, "blue"}}};
//   std::string ToString(Colour c) { return EnumToString(kColourNames, c); }
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace uafusion {

template <typename E, size_t N>
using EnumTable = std::array<std::pair<E, const char*>, N>;

// The name of e; "?" for a value outside the table (a cast from a bad integer).
template <typename E, size_t N>
std::string EnumToString(const EnumTable<E, N>& table, E e) {
  for (const auto& [value, name] : table)
    if (value == e) return name;
  return "?";
}

template <typename E, size_t N>
std::optional<E> EnumFromString(const EnumTable<E, N>& table, std::string_view s) {
  for (const auto& [value, name] : table)
    if (s == name) return value;
  return std::nullopt;
}

// "a, b, c": the accepted names, for error messages.
template <typename E, size_t N>
std::string EnumNames(const EnumTable<E, N>& table, const char* separator = ", ") {
  std::string out;
  for (const auto& [value, name] : table) out += (out.empty() ? "" : separator) + std::string(name);
  return out;
}

}  // namespace uafusion
