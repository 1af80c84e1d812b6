#include "uafusion/util/parse_number.h"

#include <cmath>
#include <exception>

namespace uafusion {

bool ParseDouble(const std::string& s, double* v) {
  try {
    size_t used = 0;
    *v = std::stod(s, &used);
    return used == s.size() && std::isfinite(*v);
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace uafusion
