#include "uafusion/features/correspondences.h"

#include <stdexcept>

namespace uafusion {

Correspondences Correspondences::Select(const std::vector<bool>& mask) const {
  if (mask.size() != size()) throw std::invalid_argument("Correspondences::Select: mask size");
  Correspondences out;
  for (size_t i = 0; i < size(); ++i)
    if (mask[i]) out.Add(x0[i], x1[i], score.empty() ? 1.0 : score[i]);
  return out;
}

}  // namespace uafusion
