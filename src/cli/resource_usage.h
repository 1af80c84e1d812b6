// Peak resident memory of this process, for the summaries of long commands (synth, prepare), so
// that a user sees memory stay flat as a set grows without an external tool.
#pragma once

#include <sys/resource.h>

namespace uafusion::cli {

inline double PeakRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // ru_maxrss is in KiB on Linux
}

}  // namespace uafusion::cli
