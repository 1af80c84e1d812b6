// A progress bar on stderr with a rate and an ETA. On a terminal it redraws one line; in a log
// (not a tty) it prints a line every 10%, so CI logs stay short.
#pragma once

#include <chrono>
#include <string>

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
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace uafusion::cli
