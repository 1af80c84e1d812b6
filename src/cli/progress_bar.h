// A progress bar on stderr with a rate and an ETA. On a terminal it redraws one line; in a log
// (not a tty) it prints a line every 10%, so CI logs stay short.
#pragma once

#include <string>

#include "uafusion/util/timer.h"

namespace uafusion::cli {

class ProgressBar {
 public:
  ProgressBar(size_t total, std::string label, bool enabled = true);
  ~ProgressBar();
  void Advance(const std::string& status = "");
  void Set(size_t done, size_t total, const std::string& status = "");  // when work resumes
  void Finish();

 private:
  void Draw(bool force);
  size_t total_, done_ = 0, last_drawn_ = static_cast<size_t>(-1);
  std::string label_, status_;
  bool enabled_, tty_, finished_ = false;
  int last_decile_ = -1;
  Timer since_start_, since_draw_;  // for the rate, and to redraw a terminal at most 10 times/s
};

}  // namespace uafusion::cli
