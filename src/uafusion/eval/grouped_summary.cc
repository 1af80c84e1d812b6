#include "uafusion/eval/grouped_summary.h"

#include <fmt/format.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <set>

namespace uafusion {

std::vector<GroupSummary> SummarizeGroups(const std::vector<GroupedResult>& results) {
  std::vector<std::string> methods;
  std::map<std::string, std::map<std::string, std::vector<const GroupedResult*>>> by;
  std::set<std::pair<size_t, std::string>> ordered;  // (grouping, label)
  for (const GroupedResult& r : results) {
    if (std::find(methods.begin(), methods.end(), r.method) == methods.end())
      methods.push_back(r.method);
    by["all"][r.method].push_back(&r);
    for (size_t k = 0; k < r.groups.size(); ++k) {
      const std::string& g = r.groups[k];
      if (g.empty() || g == "all") continue;
      by[g][r.method].push_back(&r);
      ordered.insert({k, g});
    }
  }
  std::vector<std::string> groups{"all"};
  for (const auto& [grouping, g] : ordered)
    if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
  std::vector<GroupSummary> out;
  for (const std::string& g : groups)
    for (const std::string& m : methods) {
      const auto it = by[g].find(m);
      if (it == by[g].end()) continue;
      std::vector<PoseErrors> errors;
      std::vector<double> inliers;
      int failures = 0;
      for (const GroupedResult* r : it->second) {
        errors.push_back(r->errors);
        failures += r->failed;
        inliers.push_back(r->inliers);
      }
      GroupSummary s{g, m, SummarizeErrors(errors, failures), Median(inliers),
                     std::accumulate(inliers.begin(), inliers.end(), 0.0) / inliers.size()};
      out.push_back(s);
    }
  return out;
}

std::string GroupTableMarkdown(const std::vector<GroupSummary>& rows) {
  std::string s =
      "| subset | method | pairs | fail | R mean | R median | t mean | t median | AUC@5 | AUC@10 "
      "| AUC@20 | inliers median |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const GroupSummary& r : rows) {
    const ErrorSummary& e = r.errors;
    s += fmt::format(
        "| {} | {} | {} | {} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.1f} | {:.1f} | {:.1f} | "
        "{:.0f} "
        "|\n",
        r.group, r.method, e.pairs, e.failures, e.rot_err_mean, e.rot_err_median, e.trans_err_mean,
        e.trans_err_median, e.auc5, e.auc10, e.auc20, r.inliers_median);
  }
  return s;
}

std::string GroupTableCsv(const std::vector<GroupSummary>& rows) {
  std::string s =
      "subset,method,pairs,failures,rot_err_mean,rot_err_median,trans_err_mean,trans_err_median,"
      "auc5,auc10,auc20,inliers_median,inliers_mean\n";
  for (const GroupSummary& r : rows) {
    const ErrorSummary& e = r.errors;
    s += fmt::format("{},{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n",
                     r.group, r.method, e.pairs, e.failures, e.rot_err_mean, e.rot_err_median,
                     e.trans_err_mean, e.trans_err_median, e.auc5, e.auc10, e.auc20,
                     r.inliers_median, r.inliers_mean);
  }
  return s;
}

}  // namespace uafusion
