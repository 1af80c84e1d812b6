// Fig. 8 for `uafusion analyze --cache`: spatial distance against attention percentile in the
// last attention layer, for the trained model and, as the control, the same network untrained
// (so that what the figure shows is learned, not built into the architecture).
#pragma once

#ifdef UAFUSION_WITH_TORCH
#include <filesystem>
#include <string>

namespace uafusion::cli {

struct AttentionFigureArgs {
  std::string cache;  // a training cache (uafusion prepare) of held-out pairs
  std::string model;  // empty: the shipped model
  int max_pairs = 0;  // 0: all
  bool quiet = false;
};

// Writes fig8_attention.png, fig8.csv and fig8.gp in dir and prints a summary line. Throws
// CommandError on an unreadable cache or model, or a model without attention.
void WriteAttentionFigure(const AttentionFigureArgs& args, const std::filesystem::path& dir);

}  // namespace uafusion::cli
#endif
