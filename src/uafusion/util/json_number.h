// Integers read from JSON that came from outside (model files, configs, checkpoints, calibration
// records). nlohmann's get<int>() of a float such as 1e300 is a static_cast, which is undefined
// behaviour; JsonInteger accepts an integer, or a float with an integral value, within T's
// range, and throws std::invalid_argument naming the field otherwise.
#pragma once

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace uafusion {

template <typename T>
T JsonInteger(const nlohmann::json& v, const std::string& field) {
  static_assert(std::is_integral_v<T>, "JsonInteger reads integers");
  const auto fail = [&]() -> T {
    throw std::invalid_argument(field + ": not an integer in range (" + v.dump() + ")");
  };
  if (v.is_number_unsigned()) {
    const auto u = v.get<nlohmann::json::number_unsigned_t>();
    if (u > static_cast<std::make_unsigned_t<T>>(std::numeric_limits<T>::max())) return fail();
    return static_cast<T>(u);
  }
  if (v.is_number_integer()) {
    const auto i = v.get<nlohmann::json::number_integer_t>();
    if (std::is_unsigned_v<T> && i < 0) return fail();
    if (!std::is_unsigned_v<T> &&
        (i < static_cast<nlohmann::json::number_integer_t>(std::numeric_limits<T>::min()) ||
         i > static_cast<nlohmann::json::number_integer_t>(std::numeric_limits<T>::max())))
      return fail();
    return static_cast<T>(i);
  }
  if (v.is_number_float()) {
    const double d = v.get<double>();
    // Both bounds exact in a double for the types used (int32; the int64/uint64 maximum rounds up,
    // so the upper comparison is strict).
    if (!(d == std::floor(d)) || d < static_cast<double>(std::numeric_limits<T>::min()) ||
        !(d < static_cast<double>(std::numeric_limits<T>::max()) + 1.0))
      return fail();
    return static_cast<T>(d);
  }
  return fail();
}

// A field that may be absent: its default then.
template <typename T>
T JsonInteger(const nlohmann::json& object, const std::string& field, T fallback) {
  return object.contains(field) ? JsonInteger<T>(object.at(field), field) : fallback;
}

}  // namespace uafusion
