// A wall-clock stopwatch in milliseconds (steady clock, so immune to clock changes).
#pragma once

#include <chrono>

namespace uafusion {

class Timer {
 public:
  Timer() : start_(Clock::now()) {}
  void Restart() { start_ = Clock::now(); }
  double ElapsedMs() const {
    return std::chrono::duration<double, std::milli>(Clock::now() - start_).count();
  }
  double ElapsedSeconds() const { return 1e-3 * ElapsedMs(); }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_;
};

}  // namespace uafusion
