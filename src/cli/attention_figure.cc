#include "attention_figure.h"

#ifdef UAFUSION_WITH_TORCH
#include <fmt/format.h>

#include <fstream>
#include <iostream>

#include "commands.h"
#include "gnuplot.h"
#include "network_flags.h"
#include "progress_bar.h"
#include "uafusion/train/attention_study.h"

namespace uafusion::cli {

void WriteAttentionFigure(const AttentionFigureArgs& a, const std::filesystem::path& dir) {
  PoseNet trained = LoadNetworkOrThrow(a.model);
  if (!HasAttention(trained->config()))
    throw CommandError("Fig. 8 needs a model with the attention GNN; this one has none");
  // The control: the same architecture with the trainer's initialization, never trained.
  torch::manual_seed(0);
  PoseNet untrained(trained->config());
  AttentionStudyOptions o;
  o.max_pairs = a.max_pairs;
  ProgressBar bar(0, "fig8", !a.quiet);
  std::string err;
  std::optional<std::vector<AttentionDistanceCurve>> curves = StudyAttention(
      {trained, untrained}, a.cache, o, [&](int64_t done, int64_t total) { bar.Set(done, total); },
      &err);
  bar.Finish();
  if (!curves) throw CommandError(err);
  const AttentionDistanceCurve &t = (*curves)[0], &u = (*curves)[1];
  if (t.points == 0) throw CommandError(a.cache + ": no pair with 3 or more correspondences");

  const std::filesystem::path csv = dir / "fig8.csv";
  {
    std::ofstream out(csv);
    out << "attention_percentile,distance_px_trained,distance_px_untrained,distance_px_all\n";
    for (size_t p = 0; p < t.percentile.size(); ++p)
      out << fmt::format("{:.6g},{:.6g},{:.6g},{:.6g}\n", t.percentile[p], t.mean_distance_px[p],
                         u.mean_distance_px[p], t.mean_all_px);
  }
  RunGnuplot(dir, "fig8_attention",
             fmt::format("set xlabel 'attention percentile (last attention layer)'\n"
                         "set ylabel 'spatial distance (px)'\nset key top right\n"
                         "set title 'Spatial distance to the other correspondences against "
                         "attention percentile ({} pairs, {} correspondences; Spearman trained "
                         "{:.3f}, untrained {:.3f})'\n"
                         "plot '{}' every ::1 using 1:2 with linespoints lw 2 title 'trained', "
                         "'' every ::1 using 1:3 with linespoints dt 2 title 'untrained (same "
                         "init)', '' every ::1 using 1:4 with lines dt 3 title 'mean to all'\n",
                         t.pairs, t.points, t.mean_spearman, u.mean_spearman, csv.string()));
  std::cout << fmt::format(
      "Fig. 8: {} pairs, {} correspondences; distance at the least / most attended: trained "
      "{:.1f} / {:.1f} px, untrained {:.1f} / {:.1f} px, mean to all {:.1f} px; Spearman "
      "rank correlation of attention and distance: trained {:.3f}, untrained {:.3f}\n",
      t.pairs, t.points, t.mean_distance_px.front(), t.mean_distance_px.back(),
      u.mean_distance_px.front(), u.mean_distance_px.back(), t.mean_all_px, t.mean_spearman,
      u.mean_spearman);
}

}  // namespace uafusion::cli
#endif
