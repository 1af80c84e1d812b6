#include "progress_bar.h"

#include <unistd.h>

#include <cstdio>

namespace uafusion::cli {

ProgressBar::ProgressBar(size_t total, std::string label, bool enabled)
    : total_(total),
      label_(std::move(label)),
      enabled_(enabled && total > 0),
      tty_(isatty(STDERR_FILENO)) {}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Advance(const std::string& status) {
  ++done_;
  status_ = status;
  Draw(done_ == total_);
}

void ProgressBar::Set(size_t done, size_t total, const std::string& status) {
  done_ = done;
  total_ = total;
  status_ = status;
  Draw(done_ == total_);
}

void ProgressBar::Finish() {
  if (finished_ || !enabled_) return;
  finished_ = true;
  if (last_drawn_ != done_) Draw(true);
  if (tty_) std::fputc('\n', stderr);
}

void ProgressBar::Draw(bool force) {
  if (!enabled_) return;
  const double elapsed = since_start_.ElapsedSeconds();
  if (tty_) {
    if (!force && since_draw_.ElapsedSeconds() < 0.1) return;
  } else {
    const int decile = static_cast<int>(10 * done_ / total_);
    if (!force && decile == last_decile_) return;
    if (force && decile == last_decile_ && done_ != total_) return;
    last_decile_ = decile;
  }
  since_draw_.Restart();
  last_drawn_ = done_;
  const double rate = elapsed > 0 ? done_ / elapsed : 0.0;
  const double eta = rate > 0 ? (total_ - done_) / rate : 0.0;
  const int width = 30;
  const int fill = static_cast<int>(width * done_ / total_);
  std::string bar(fill, '=');
  if (fill < width) bar += '>' + std::string(width - fill - 1, ' ');
  std::fprintf(stderr, "%s%s [%s] %zu/%zu %.1f/s ETA %02d:%02d %s%s", tty_ ? "\r" : "",
               label_.c_str(), bar.c_str(), done_, total_, rate, static_cast<int>(eta) / 60,
               static_cast<int>(eta) % 60, status_.c_str(), tty_ ? "\033[K" : "\n");
  std::fflush(stderr);
}

}  // namespace uafusion::cli
