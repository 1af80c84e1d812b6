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
//   reliability.png                          observed against expected coverage of |z| <= k at
//                                            10 levels, per method and parameter (the CSV's
//                                            level is k in sigma, expected a Gaussian's share)
//   zscores.png                              histograms of z = error / sigma in bins of 0.5 over
//                                            [-5, 5] (the CSV adds under- and overflow counts)
// gnuplot (Debian's gnuplot-nox) draws: it is a real plotting program, each figure's script is
// left beside its PNG to restyle, and no C++ plotting API is needed.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "attention_figure.h"
#include "commands.h"
#include "gnuplot.h"
#include "uafusion/eval/sigma_calibration.h"
#include "uafusion/geometry/pose_parameterization.h"
#include "uafusion/util/atomic_file.h"

namespace uafusion::cli {

namespace {

namespace fs = std::filesystem;

// A CSV built in memory and written whole by close(), atomically and checked: a failed write (a
// full disk, a read-only folder) is a one-line error, never a silently short figure source.
class CsvFile {
 public:
  explicit CsvFile(fs::path path) : path_(std::move(path)) {}
  template <typename T>
  CsvFile& operator<<(const T& v) {
    text_ << v;
    return *this;
  }
  void close() {
    std::string error;
    if (!WriteStringAtomically(path_.string(), "a figure's CSV", text_.str(), &error))
      throw CommandError(error);
  }

 private:
  fs::path path_;
  std::ostringstream text_;
};

struct Row {
  double e_t[3], e_r[3];                                                                // g, d, f
  PoseVector lambda[3] = {PoseVector::Zero(), PoseVector::Zero(), PoseVector::Zero()};  // g, d, f
  PoseVector theta_gt;
  // For the calibration table, when the JSONL has them: theta of g, d, f and lambda_f.
  bool has_estimates = false;
  PoseVector theta[3];
  double h_ratio = 0, inliers = 0, forward_deg = 0, rot_gt_deg = 0;
  bool geometry_failed = false;  // no geometric pose: Fig. 6a draws these apart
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
      // Older results lack geometric_status; their failures have lambda_g = 0 throughout.
      r.geometry_failed = j.contains("geometric_status") ? j.at("geometric_status") != "success"
                                                         : r.lambda[0].isZero();
      if (j.contains("theta_g") && j.contains("theta_f") && j.contains("lambda_f")) {
        r.has_estimates = true;
        for (int k = 0; k < 3; ++k) r.theta[k] = Vec(j.at(std::string("theta_") + s[k]));
        r.lambda[2] = Vec(j.at("lambda_f"));
      }
      r.h_ratio = j.value("h_ratio", 0.0);
      r.inliers = j.value("inliers", 0.0);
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

// One figure of errors in quantile bins of x.
struct BinnedFigure {
  std::string name;                     // of the CSV, the script and the PNG
  std::string title, xlabel;            // in words
  std::function<double(const Row&)> x;  // what is binned
  double failed_x = -0.15;  // where pairs whose geometry failed are drawn, if apart, left of x >= 0
};

// Quantile bins of f.x over rows, at most `bins` of 5 pairs or more: one CSV line a bin with the
// mean x, its pair count and the mean errors.
void WriteBins(const fs::path& path, const std::vector<Row>& rows, const BinnedFigure& f,
               int bins) {
  std::vector<const Row*> sorted;
  for (const Row& r : rows) sorted.push_back(&r);
  std::sort(sorted.begin(), sorted.end(),
            [&](const Row* a, const Row* b) { return f.x(*a) < f.x(*b); });
  CsvFile csv(path);
  csv << "x,pairs,e_t_g,e_t_d,e_t_f,e_R_g,e_R_d,e_R_f\n";
  const size_t n = sorted.size();
  const int nb = n == 0 ? 0 : std::max(1, std::min<int>(bins, n / 5));
  for (int b = 0; b < nb; ++b) {
    const size_t lo = b * n / nb, hi = (b + 1) * n / nb;
    double sx = 0, s[6] = {0, 0, 0, 0, 0, 0};
    for (size_t i = lo; i < hi; ++i) {
      sx += f.x(*sorted[i]);
      for (int k = 0; k < 3; ++k) s[k] += sorted[i]->e_t[k], s[3 + k] += sorted[i]->e_r[k];
    }
    const double c = double(hi - lo);
    csv << fmt::format("{:.6g},{}", sx / c, hi - lo);
    for (double v : s) csv << fmt::format(",{:.6g}", v / c);
    csv << "\n";
  }
  csv.close();
}

// f as a figure of rows in bins, and of `failed` (pairs whose geometry failed) as one point per
// error at x = f.failed_x, written to NAME_failed.csv; their geometric error (180) is left out.
void Binned(const fs::path& dir, const BinnedFigure& f, const std::vector<Row>& rows,
            const std::vector<Row>& failed, int bins) {
  const std::string csv = (dir / (f.name + ".csv")).string();
  WriteBins(csv, rows, f, bins);
  std::string body =
      fmt::format("set xlabel '{}'\nset ylabel 'mean error (deg)'\nset title '{} ({} pairs)'\n",
                  f.xlabel, f.title, rows.size() + failed.size());
  std::vector<std::string> series;
  if (!rows.empty())
    series.push_back(
        fmt::format("'{}' every ::1 using 1:3 with linespoints lc 1 title 'E_t geometric', "
                    "'' every ::1 using 1:4 with linespoints lc 2 title 'E_t DNN', "
                    "'' every ::1 using 1:5 with linespoints lc 3 lw 2 title 'E_t fused', "
                    "'' every ::1 using 1:6 with linespoints lc 4 dt 2 title 'E_R geometric', "
                    "'' every ::1 using 1:8 with linespoints lc 5 dt 2 lw 2 title 'E_R fused'",
                    csv));
  if (!failed.empty()) {
    const std::string csv_failed = (dir / (f.name + "_failed.csv")).string();
    BinnedFigure apart = f;
    apart.x = [x = f.failed_x](const Row&) { return x; };
    WriteBins(csv_failed, failed, apart, 1);
    body +=
        fmt::format("set xrange [{}:*]\nset xtics 0, 0.1\nset xtics add ('geometry failed' {})\n",
                    f.failed_x - 0.1, f.failed_x);
    series.push_back(fmt::format(
        "'{}' every ::1 using 1:4 with points pt 5 ps 1.5 lc 2 title 'geometry failed ({} pairs): "
        "DNN and fused errors', '' every ::1 using 1:5 with points pt 5 ps 1.5 lc 3 notitle, "
        "'' every ::1 using 1:8 with points pt 4 ps 1.5 lc 5 notitle",
        csv_failed, failed.size()));
  }
  RunGnuplot(dir, f.name, body + "plot " + fmt::format("{}", fmt::join(series, ", ")) + "\n");
}

constexpr const char* kMethodNames[3] = {"geometric", "dnn", "fused"};

// The errors e of one parameter of one method (k: g, d, f) and their inverse variances lambda,
// over the pairs with estimates. Geometry counts only where it gave a pose (lambda_g > 0).
struct ParamSamples {
  std::vector<double> e, lambda;

  std::vector<double> Z2() const {  // e^2 * lambda
    std::vector<double> z2;
    for (size_t i = 0; i < e.size(); ++i) z2.push_back(e[i] * e[i] * lambda[i]);
    return z2;
  }
  std::vector<double> Z() const {  // e / sigma = e * sqrt(lambda)
    std::vector<double> z;
    for (size_t i = 0; i < e.size(); ++i) z.push_back(e[i] * std::sqrt(lambda[i]));
    return z;
  }
};

ParamSamples SamplesOf(const std::vector<Row>& rows, int k, int p) {
  ParamSamples s;
  for (const Row& r : rows) {
    if (!r.has_estimates || !(r.lambda[k][p] > 0)) continue;
    s.e.push_back(ThetaDifference(r.theta_gt, r.theta[k])[p]);
    s.lambda.push_back(r.lambda[k][p]);
  }
  return s;
}

// Is each method's sigma honest? Per parameter, the share of pairs whose error is within 1 and 2
// sigma (a Gaussian gives 68.3% and 95.4%) and the median of z^2 = error^2 * lambda (0.455).
void WriteCalibration(const fs::path& dir, const std::vector<Row>& rows) {
  CsvFile csv(dir / "calibration.csv");
  csv << "method,param,pairs,within_1_sigma,within_2_sigma,median_z2\n";
  std::string table =
      fmt::format("calibration ({}% / {}% within 1 / 2 sigma for a Gaussian):\n", 68.3, 95.4);
  for (int k = 0; k < 3; ++k) {
    table += fmt::format("  {:<9}", kMethodNames[k]);
    for (int p = 0; p < kNumPoseParams; ++p) {
      std::vector<double> z2 = SamplesOf(rows, k, p).Z2();
      if (z2.empty()) continue;
      const double n = double(z2.size());
      const double in1 =
          100.0 * std::count_if(z2.begin(), z2.end(), [](double z) { return z <= 1; }) / n;
      const double in2 =
          100.0 * std::count_if(z2.begin(), z2.end(), [](double z) { return z <= 4; }) / n;
      std::nth_element(z2.begin(), z2.begin() + z2.size() / 2, z2.end());
      csv << fmt::format("{},{},{},{:.2f},{:.2f},{:.6g}\n", kMethodNames[k], kPoseParamNames[p],
                         z2.size(), in1, in2, z2[z2.size() / 2]);
      table += fmt::format("  {} {:.0f}/{:.0f}%", kPoseParamNames[p], in1, in2);
    }
    table += "\n";
  }
  csv.close();
  std::cout << table;
}

// The reliability diagram: per method and parameter, the share of |z| <= k (observed) against a
// Gaussian's (expected) at the 10 levels of ReliabilityLevels(); one panel a method, with the
// diagonal an honest sigma would follow.
void WriteReliability(const fs::path& dir, const std::vector<Row>& rows) {
  const std::vector<double> levels = ReliabilityLevels();
  const std::string path = (dir / "reliability.csv").string();
  CsvFile csv(path);
  csv << "method,param,level,expected,observed,samples\n";
  std::string panels;
  int line = 1;  // of the CSV, 0 being its header
  for (int k = 0; k < 3; ++k) {
    panels += fmt::format(
        "set title '{}: observed against expected coverage'\n"
        "plot x with lines dt 2 lc 'black' title 'y = x (honest sigma)'",
        kMethodNames[k]);
    for (int p = 0; p < kNumPoseParams; ++p) {
      const std::vector<double> z = SamplesOf(rows, k, p).Z();
      if (z.empty()) continue;
      const std::vector<double> observed = ObservedCoverage(z, levels);
      for (size_t i = 0; i < levels.size(); ++i)
        csv << fmt::format("{},{},{:.6g},{:.6g},{:.6g},{}\n", kMethodNames[k], kPoseParamNames[p],
                           NormalQuantileForCoverage(levels[i]), levels[i], observed[i], z.size());
      panels += fmt::format(", '{}' every ::{}::{} using 4:5 with linespoints title '{} ({})'",
                            path, line, line + levels.size() - 1, kPoseParamNames[p], z.size());
      line += static_cast<int>(levels.size());
    }
    panels += "\n";
  }
  csv.close();
  RunGnuplot(dir, "reliability",
             fmt::format("set multiplot layout 1,3 title 'Reliability of sigma: share of errors "
                         "within k sigma, observed against a Gaussian ({} pairs)'\n"
                         "set xlabel 'expected coverage (Gaussian)'\nset ylabel 'observed "
                         "coverage'\nset xrange [0:1]\nset yrange [0:1]\nset size ratio 1\n{}"
                         "unset multiplot\n",
                         rows.size(), panels),
             {1500, 560, 10});
}

constexpr int kZBins = 20;          // of 0.5 over [-5, 5]
constexpr double kZBinWidth = 0.5;  // in sigma

// Counts of z in kZBins bins over [-5, 5], with underflow first and overflow last.
std::vector<int> ZHistogram(const std::vector<double>& z) {
  std::vector<int> counts(kZBins + 2, 0);
  for (double v : z) {
    if (std::isnan(v)) {  // no bin holds it: counted with the overflow, never cast to an int
      counts[kZBins + 1]++;
      continue;
    }
    const double b = std::floor((v + kZBins * kZBinWidth / 2) / kZBinWidth);
    counts[b < 0 ? 0 : b >= kZBins ? kZBins + 1 : static_cast<int>(b) + 1]++;
  }
  return counts;
}

// The z-score histograms, a column per method and parameter, and their densities against the
// standard normal's, one panel a method.
void WriteZScores(const fs::path& dir, const std::vector<Row>& rows) {
  const std::string path = (dir / "zscores.csv").string();
  std::vector<std::vector<int>> counts;
  std::string header = "lo,hi", panels;
  for (int k = 0; k < 3; ++k) {
    panels += fmt::format(
        "set title '{}: z = error / sigma per parameter'\n"
        "plot exp(-x*x/2)/sqrt(2*pi) with lines lw 2 lc 'black' title 'standard normal'",
        kMethodNames[k]);
    for (int p = 0; p < kNumPoseParams; ++p) {
      const std::vector<double> z = SamplesOf(rows, k, p).Z();
      counts.push_back(ZHistogram(z));
      header += fmt::format(",{}_{}", kMethodNames[k], kPoseParamNames[p]);
      if (z.empty()) continue;
      panels += fmt::format(
          ", '{}' every ::2::{} using (($1+$2)/2):(${}/{}) with histeps title '{} ({} of {} "
          "outside +-5)'",
          path, kZBins + 1, counts.size() + 2, z.size() * kZBinWidth, kPoseParamNames[p],
          counts.back().front() + counts.back().back(), z.size());
    }
    panels += "\n";
  }
  CsvFile csv(path);
  csv << header << "\n";
  for (int b = 0; b < kZBins + 2; ++b) {
    const double lo = -kZBins * kZBinWidth / 2 + (b - 1) * kZBinWidth;
    csv << (b == 0 ? std::string("-inf") : fmt::format("{:g}", lo)) << ","
        << (b == kZBins + 1 ? std::string("inf") : fmt::format("{:g}", lo + kZBinWidth));
    for (const std::vector<int>& c : counts) csv << "," << c[b];
    csv << "\n";
  }
  csv.close();
  RunGnuplot(dir, "zscores",
             fmt::format("set multiplot layout 1,3 title 'Histograms of z = error / sigma "
                         "against the standard normal density ({} pairs)'\n"
                         "set xlabel 'z'\nset ylabel 'density'\nset xrange [-5:5]\n"
                         "set key top right\n{}unset multiplot\n",
                         rows.size(), panels),
             {1500, 520, 10});
}

// `order` (row indices) sorted by key, ascending. std::sort is not stable: ties keep whatever
// order the sort leaves, so the figures sort the same starting order as they always have.
std::vector<int> SortedBy(std::vector<int> order, const std::vector<Row>& rows,
                          const std::function<double(const Row&)>& key) {
  std::sort(order.begin(), order.end(), [&](int i, int j) { return key(rows[i]) < key(rows[j]); });
  return order;
}

// Fig. 4: E_t and E_R of g, d, f against the pairs sorted by geometric translation confidence
// 1/sigma_t^2 = lambda_alpha + lambda_beta, each a moving mean over w pairs. Returns the order.
std::vector<int> WriteFig4(const fs::path& dir, const std::vector<Row>& rows, int w) {
  const int n = static_cast<int>(rows.size());
  auto confidence = [](const Row& r) { return r.lambda[0][kAlpha] + r.lambda[0][kBeta]; };
  std::vector<int> rank(n);
  std::iota(rank.begin(), rank.end(), 0);
  const std::vector<int> order = SortedBy(rank, rows, confidence);
  std::vector<std::vector<double>> series(6);
  for (int i : order)
    for (int k = 0; k < 3; ++k)
      series[k].push_back(rows[i].e_t[k]), series[3 + k].push_back(rows[i].e_r[k]);
  for (auto& s : series) s = Smooth(s, w);
  {
    CsvFile csv(dir / "fig4.csv");
    csv << "rank,inv_var_t_g,e_t_g,e_t_d,e_t_f,e_R_g,e_R_d,e_R_f\n";
    for (int k = 0; k < n; ++k) {
      csv << fmt::format("{},{:.6g}", k, confidence(rows[order[k]]));
      for (const auto& s : series) csv << fmt::format(",{:.6g}", s[k]);
      csv << "\n";
    }
    csv.close();
  }
  const std::string csv4 = (dir / "fig4.csv").string();
  for (int t = 0; t < 2; ++t)
    RunGnuplot(
        dir, t == 0 ? "fig4_translation" : "fig4_rotation",
        fmt::format("set xlabel 'pairs sorted by geometric 1/sigma_t^2 (low to high)'\n"
                    "set ylabel '{} error (deg), moving mean over {}'\nset title '{} error of each "
                    "method against the geometric translation confidence ({} pairs)'\n"
                    "plot '{}' every ::1 using 1:{} with lines title 'geometric', "
                    "'' every ::1 using 1:{} with lines title 'DNN', "
                    "'' every ::1 using 1:{} with lines lw 2 title 'fused'\n",
                    t == 0 ? "translation" : "rotation", w, t == 0 ? "Translation" : "Rotation", n,
                    csv4, 3 + 3 * t, 4 + 3 * t, 5 + 3 * t));
  return order;
}

// Fig. 5: lambda_g and lambda_d per parameter against the pairs sorted by E_t,g, starting from
// Fig. 4's order (ties, such as failures at 180, stay as that sort leaves them).
void WriteFig5(const fs::path& dir, const std::vector<Row>& rows,
               const std::vector<int>& fig4_order) {
  const std::vector<int> order = SortedBy(fig4_order, rows, [](const Row& r) { return r.e_t[0]; });
  {
    CsvFile csv(dir / "fig5.csv");
    csv << "rank,e_t_g";
    for (const char* p : kPoseParamNames) csv << ",lambda_g_" << p << ",lambda_d_" << p;
    csv << "\n";
    for (size_t k = 0; k < order.size(); ++k) {
      const Row& r = rows[order[k]];
      csv << fmt::format("{},{:.6g}", k, r.e_t[0]);
      for (int p = 0; p < kNumPoseParams; ++p)
        csv << fmt::format(",{:.6g},{:.6g}", std::max(r.lambda[0][p], 1e-3), r.lambda[1][p]);
      csv << "\n";
    }
    csv.close();
  }
  std::string body =
      "set logscale y\nset multiplot layout 2,3 title 'Inverse variances 1/sigma^2 (1/rad^2) of "
      "geometry and the DNN per parameter, pairs sorted by the geometric translation error'\n"
      "set xlabel 'pairs sorted by E_t geometric (low to high)'\n";
  for (int p = 0; p < kNumPoseParams; ++p)
    body += fmt::format(
        "set title '1/sigma^2 of {}'\nplot '{}' every ::1 using 1:{} with points pt 7 ps 0.3 title "
        "'geometric (0 shown as 1e-3)', '' every ::1 using 1:{} with points pt 7 ps 0.3 title "
        "'DNN'\n",
        kPoseParamNames[p], (dir / "fig5.csv").string(), 3 + 2 * p, 4 + 2 * p);
  body += "unset multiplot\n";
  RunGnuplot(dir, "fig5_inverse_variances", body, {1400, 800, 10});
}

// Fig. 6: errors in quantile bins of H_ratio (the pairs whose geometry failed apart: they have
// no homography ratio), of the forward angle (translating pairs only, when there are 10), and of
// the inlier count.
void WriteFig6(const fs::path& dir, const std::vector<Row>& rows) {
  std::vector<Row> solved, failed, translating;
  for (const Row& r : rows) {
    (r.geometry_failed ? failed : solved).push_back(r);
    if (r.rot_gt_deg < 5.0) translating.push_back(r);
  }
  Binned(dir,
         {"fig6a_h_ratio", "Errors against the homography inlier ratio",
          "H_ratio (homography inliers / inliers)", [](const Row& r) { return r.h_ratio; }},
         solved, failed, 8);
  if (translating.size() >= 10)
    Binned(dir,
           {"fig6b_forward", "Errors of translating pairs against the forward angle",
            "phi_forward: angle between t and the z-axis (deg); rotation < 5 deg",
            [](const Row& r) { return r.forward_deg; }},
           translating, {}, 8);
  Binned(dir,
         {"fig6c_inliers", "Errors against the geometric inlier count", "geometric inliers",
          [](const Row& r) { return r.inliers; }},
         rows, {}, 8);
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
  WriteFig5(dir, rows, WriteFig4(dir, rows, w));
  WriteFig6(dir, rows);
  std::cout << fmt::format("{} pairs; figures and CSVs in {} (smoothing window {})\n", n,
                           dir.string(), w);
  WriteCalibration(dir, rows);
  WriteReliability(dir, rows);
  WriteZScores(dir, rows);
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
