// uafusion analyze RESULTS.jsonl --out DIR [--window W]: the paper's analysis figures from the
// JSONL of `eval --method fused` (or dnn) alone, as PNG through gnuplot, each with its CSV.
//   fig4_translation.png, fig4_rotation.png  E_g, E_d, E_f against the pairs sorted by geometric
//                                            1/sigma_t^2 = lambda_alpha + lambda_beta, smoothed
//   fig5_inverse_variances.png               lambda_g and lambda_d per parameter, sorted by E_t,g
//   fig6a_h_ratio.png, fig6b_forward.png,    errors against H_ratio, against the angle between t
//   fig6c_inliers.png                        and the z-axis (rotation under 5 deg), and against
//                                            the inlier count, in quantile bins
//   fig8_attention.png (with --cache)        distance against attention percentile
//   calibration.csv                          share of errors within 1 and 2 sigma per method
// gnuplot (Debian's gnuplot-nox) draws: it is a real plotting program, each figure's script is
// left beside its PNG to restyle, and no C++ plotting API is needed.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numeric>

#include "attention_figure.h"
#include "commands.h"
#include "gnuplot.h"
#include "uafusion/geometry/pose_parameterization.h"

namespace uafusion::cli {

namespace {

namespace fs = std::filesystem;

struct Row {
  double e_t[3], e_r[3];                                                                // g, d, f
  PoseVector lambda[3] = {PoseVector::Zero(), PoseVector::Zero(), PoseVector::Zero()};  // g, d, f
  PoseVector theta_gt;
  // For the calibration table, when the JSONL has them: theta of g, d, f and lambda_f.
  bool has_estimates = false;
  PoseVector theta[3];
  double h_ratio = 0, inliers = 0, forward_deg = 0, rot_gt_deg = 0;
};

struct AnalyzeArgs {
  std::string results, out;
  int window = 0;
#ifdef UAFUSION_WITH_TORCH
  AttentionFigureArgs attention;
#endif
};

PoseVector Vec(const nlohmann::json& j) {
  PoseVector v;
  for (int i = 0; i < 5; ++i) v[i] = j.at(i).get<double>();
  return v;
}

std::vector<Row> ReadRows(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CommandError("cannot read " + path);
  std::vector<Row> rows;
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.empty()) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const std::exception& e) {
      throw CommandError(fmt::format("{}:{}: not JSON", path, n));
    }
    if (!j.contains("theta_d") || j.value("method", "") == "dnn") continue;  // one line a pair
    try {
      Row r;
      const char* s[3] = {"g", "d", "f"};
      for (int k = 0; k < 3; ++k) {
        r.e_t[k] = j.at(std::string("err_t_") + s[k]).get<double>();
        r.e_r[k] = j.at(std::string("err_R_") + s[k]).get<double>();
      }
      r.lambda[0] = Vec(j.at("lambda_g"));
      r.lambda[1] = Vec(j.at("lambda_d"));
      r.theta_gt = Vec(j.at("theta_gt"));
      if (j.contains("theta_g") && j.contains("theta_f") && j.contains("lambda_f")) {
        r.has_estimates = true;
        for (int k = 0; k < 3; ++k) r.theta[k] = Vec(j.at(std::string("theta_") + s[k]));
        r.lambda[2] = Vec(j.at("lambda_f"));
      }
      r.h_ratio = j.value("h_ratio", 0.0);
      r.inliers = j.value("inliers", 0);
      const RelativePose gt = PoseFromTheta(r.theta_gt);
      r.forward_deg = std::acos(std::clamp(std::abs(gt.t.z()), 0.0, 1.0)) * 180 / M_PI;
      r.rot_gt_deg = std::acos(std::clamp((gt.R.trace() - 1) / 2, -1.0, 1.0)) * 180 / M_PI;
      rows.push_back(r);
    } catch (const std::exception& e) {
      throw CommandError(
          fmt::format("{}:{}: needs the fields of eval --method fused ({})", path, n, e.what()));
    }
  }
  if (rows.size() < 10)
    throw CommandError(fmt::format("{}: {} pairs with fused results; analyze needs 10 or more",
                                   path, rows.size()));
  return rows;
}

// Moving average over a centred window (shrunk at the ends).
std::vector<double> Smooth(const std::vector<double>& v, int w) {
  std::vector<double> out(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    const size_t a = i >= size_t(w / 2) ? i - w / 2 : 0, b = std::min(v.size(), i + w / 2 + 1);
    out[i] = std::accumulate(v.begin() + a, v.begin() + b, 0.0) / double(b - a);
  }
  return out;
}

// Quantile bins of x: mean x and mean errors per bin.
void Binned(const fs::path& dir, const std::string& name, const std::vector<Row>& rows,
            const std::function<double(const Row&)>& x, const std::string& xlabel, int bins) {
  std::vector<const Row*> sorted;
  for (const Row& r : rows) sorted.push_back(&r);
  std::sort(sorted.begin(), sorted.end(),
            [&](const Row* a, const Row* b) { return x(*a) < x(*b); });
  std::ofstream csv(dir / (name + ".csv"));
  csv << "x,pairs,e_t_g,e_t_d,e_t_f,e_R_g,e_R_d,e_R_f\n";
  const size_t n = sorted.size();
  const int nb = std::max(1, std::min<int>(bins, n / 5));
  for (int b = 0; b < nb; ++b) {
    const size_t lo = b * n / nb, hi = (b + 1) * n / nb;
    double sx = 0, s[6] = {0, 0, 0, 0, 0, 0};
    for (size_t i = lo; i < hi; ++i) {
      sx += x(*sorted[i]);
      for (int k = 0; k < 3; ++k) s[k] += sorted[i]->e_t[k], s[3 + k] += sorted[i]->e_r[k];
    }
    const double c = double(hi - lo);
    csv << fmt::format("{:.6g},{}", sx / c, hi - lo);
    for (double v : s) csv << fmt::format(",{:.6g}", v / c);
    csv << "\n";
  }
  csv.close();
  RunGnuplot(
      dir, name,
      fmt::format("set xlabel '{}'\nset ylabel 'mean error (deg)'\nset title '{} ({} pairs)'\n"
                  "plot '{}' every ::1 using 1:3 with linespoints title 'E_t geometric', "
                  "'' every ::1 using 1:4 with linespoints title 'E_t DNN', "
                  "'' every ::1 using 1:5 with linespoints lw 2 title 'E_t fused', "
                  "'' every ::1 using 1:6 with linespoints dt 2 title 'E_R geometric', "
                  "'' every ::1 using 1:8 with linespoints dt 2 lw 2 title 'E_R fused'\n",
                  xlabel, name, n, (dir / (name + ".csv")).string()));
}

// Is each method's sigma honest? Per parameter, the share of pairs whose error is within 1 and 2
// sigma (a Gaussian gives 68.3% and 95.4%) and the median of z^2 = error^2 * lambda (0.455).
// Geometry counts only where it gave a pose (lambda_g > 0).
void WriteCalibration(const fs::path& dir, const std::vector<Row>& rows) {
  std::ofstream csv(dir / "calibration.csv");
  csv << "method,param,pairs,within_1_sigma,within_2_sigma,median_z2\n";
  const char* names[3] = {"geometric", "dnn", "fused"};
  std::string table =
      fmt::format("calibration ({}% / {}% within 1 / 2 sigma for a Gaussian):\n", 68.3, 95.4);
  for (int k = 0; k < 3; ++k) {
    table += fmt::format("  {:<9}", names[k]);
    for (int p = 0; p < kNumPoseParams; ++p) {
      std::vector<double> z2;
      for (const Row& r : rows) {
        if (!r.has_estimates || !(r.lambda[k][p] > 0)) continue;
        const double e = ThetaDifference(r.theta_gt, r.theta[k])[p];
        z2.push_back(e * e * r.lambda[k][p]);
      }
      if (z2.empty()) continue;
      const double n = double(z2.size());
      const double in1 =
          100.0 * std::count_if(z2.begin(), z2.end(), [](double z) { return z <= 1; }) / n;
      const double in2 =
          100.0 * std::count_if(z2.begin(), z2.end(), [](double z) { return z <= 4; }) / n;
      std::nth_element(z2.begin(), z2.begin() + z2.size() / 2, z2.end());
      csv << fmt::format("{},{},{},{:.2f},{:.2f},{:.6g}\n", names[k], kPoseParamNames[p], z2.size(),
                         in1, in2, z2[z2.size() / 2]);
      table += fmt::format("  {} {:.0f}/{:.0f}%", kPoseParamNames[p], in1, in2);
    }
    table += "\n";
  }
  std::cout << table;
}

int Run(const AnalyzeArgs& a) {
#ifdef UAFUSION_WITH_TORCH
  // Fail before any figure is written.
  if (!a.attention.cache.empty() && !fs::is_regular_file(a.attention.cache))
    throw CommandError("cannot read " + a.attention.cache);
#endif
  const std::vector<Row> rows = ReadRows(a.results);
  const fs::path dir = a.out;
  fs::create_directories(dir);
  const int n = static_cast<int>(rows.size());
  // The paper smooths over 300 of its test pairs; the same share of ours.
  const int w = a.window > 0 ? a.window : std::max(5, n / 10);

  // Fig. 4: errors against geometric translation confidence.
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int i, int j) {
    return rows[i].lambda[0][kAlpha] + rows[i].lambda[0][kBeta] <
           rows[j].lambda[0][kAlpha] + rows[j].lambda[0][kBeta];
  });
  std::vector<std::vector<double>> series(6);
  for (int i : order)
    for (int k = 0; k < 3; ++k)
      series[k].push_back(rows[i].e_t[k]), series[3 + k].push_back(rows[i].e_r[k]);
  for (auto& s : series) s = Smooth(s, w);
  {
    std::ofstream csv(dir / "fig4.csv");
    csv << "rank,inv_var_t_g,e_t_g,e_t_d,e_t_f,e_R_g,e_R_d,e_R_f\n";
    for (int k = 0; k < n; ++k) {
      const Row& r = rows[order[k]];
      csv << fmt::format("{},{:.6g}", k, r.lambda[0][kAlpha] + r.lambda[0][kBeta]);
      for (const auto& s : series) csv << fmt::format(",{:.6g}", s[k]);
      csv << "\n";
    }
  }
  const std::string csv4 = (dir / "fig4.csv").string();
  for (int t = 0; t < 2; ++t)
    RunGnuplot(
        dir, t == 0 ? "fig4_translation" : "fig4_rotation",
        fmt::format(
            "set xlabel 'pairs sorted by geometric 1/sigma_t^2 (low to high)'\n"
            "set ylabel '{} error (deg), moving mean over {}'\nset title 'Fig. 4 ({} pairs)'\n"
            "plot '{}' every ::1 using 1:{} with lines title 'geometric', "
            "'' every ::1 using 1:{} with lines title 'DNN', "
            "'' every ::1 using 1:{} with lines lw 2 title 'fused'\n",
            t == 0 ? "translation" : "rotation", w, n, csv4, 3 + 3 * t, 4 + 3 * t, 5 + 3 * t));

  // Fig. 5: inverse variances per parameter, sorted by E_t,g.
  std::sort(order.begin(), order.end(),
            [&](int i, int j) { return rows[i].e_t[0] < rows[j].e_t[0]; });
  {
    std::ofstream csv(dir / "fig5.csv");
    csv << "rank,e_t_g";
    for (const char* p : kPoseParamNames) csv << ",lambda_g_" << p << ",lambda_d_" << p;
    csv << "\n";
    for (int k = 0; k < n; ++k) {
      const Row& r = rows[order[k]];
      csv << fmt::format("{},{:.6g}", k, r.e_t[0]);
      for (int p = 0; p < 5; ++p)
        csv << fmt::format(",{:.6g},{:.6g}", std::max(r.lambda[0][p], 1e-3), r.lambda[1][p]);
      csv << "\n";
    }
  }
  std::string body = "set terminal pngcairo size 1400,800 font 'sans,10'\nset output '" +
                     (dir / "fig5_inverse_variances.png").string() +
                     "'\nset logscale y\nset multiplot layout 2,3 title 'Fig. 5: 1/sigma^2 "
                     "(1/rad^2), pairs sorted by E_t geometric'\n";
  for (int p = 0; p < 5; ++p)
    body += fmt::format(
        "set title '{}'\nplot '{}' every ::1 using 1:{} with points pt 7 ps 0.3 title "
        "'geometric (0 shown as 1e-3)', '' every ::1 using 1:{} with points pt 7 ps 0.3 title "
        "'DNN'\n",
        kPoseParamNames[p], (dir / "fig5.csv").string(), 3 + 2 * p, 4 + 2 * p);
  body += "unset multiplot\n";
  RunGnuplot(dir, "fig5_inverse_variances", body);

  // Fig. 6.
  Binned(
      dir, "fig6a_h_ratio", rows, [](const Row& r) { return r.h_ratio; },
      "H_ratio (homography inliers / inliers)", 8);
  std::vector<Row> translating;
  for (const Row& r : rows)
    if (r.rot_gt_deg < 5.0) translating.push_back(r);
  if (translating.size() >= 10)
    Binned(
        dir, "fig6b_forward", translating, [](const Row& r) { return r.forward_deg; },
        "phi_forward: angle between t and the z-axis (deg); rotation < 5 deg", 8);
  Binned(
      dir, "fig6c_inliers", rows, [](const Row& r) { return r.inliers; }, "geometric inliers", 8);
  std::cout << fmt::format("{} pairs; figures and CSVs in {} (smoothing window {})\n", n,
                           dir.string(), w);
  WriteCalibration(dir, rows);
#ifdef UAFUSION_WITH_TORCH
  if (!a.attention.cache.empty()) WriteAttentionFigure(a.attention, dir);
#endif
  return 0;
}

}  // namespace

void AddAnalyzeCommand(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<AnalyzeArgs>();
  CLI::App* sub = app.add_subcommand(
      "analyze", "The paper's analysis figures (PNG + CSV) from eval --method fused results");
  sub->add_option("RESULTS", a->results, "JSONL from eval --method fused")->required();
  sub->add_option("--out", a->out, "Output folder")->required();
  sub->add_option("--window", a->window, "Smoothing window of Fig. 4 (default: pairs / 10)");
#ifdef UAFUSION_WITH_TORCH
  sub->add_option("--cache", a->attention.cache,
                  "Fig. 8: a training cache (uafusion prepare) of held-out pairs to run the "
                  "model's attention over");
  sub->add_option("--model", a->attention.model, "Fig. 8: the model (default: the shipped one)");
  sub->add_option("--attention-pairs", a->attention.max_pairs,
                  "Fig. 8: pairs of the cache to use (default: all)");
  sub->add_flag("--quiet", a->attention.quiet, "No progress bar");
#endif
  sub->callback([a, exit_code] { *exit_code = Run(*a); });
}

}  // namespace uafusion::cli
