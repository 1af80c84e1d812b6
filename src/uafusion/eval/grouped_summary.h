// Error statistics per subset (preset, motion type, texture, ...) and per method, as Markdown and
// CSV tables: the realism table of the synthetic sets and the paper's Table-1 layout.
#pragma once

#include <string>
#include <vector>

#include "uafusion/eval/pose_metrics.h"

namespace uafusion {

struct GroupedResult {
  // The subsets it counts in beside "all", one per grouping: {"indoor/sideways"} for the crossed
  // grouping preset,motion; {"indoor", "sideways"} for the two groupings preset;motion.
  std::vector<std::string> groups;
  std::string method;  // e.g. "geometric"
  PoseErrors errors;   // 180/180 for a failure
  bool failed = false;
  int inliers = 0;
};

struct GroupSummary {
  std::string group, method;
  ErrorSummary errors;
  double inliers_median = 0.0;
  double inliers_mean = 0.0;
};

// Rows for "all" first, then the groups of the first grouping in name order, then the second's,
// and so on; methods in first-seen order.
std::vector<GroupSummary> SummarizeGroups(const std::vector<GroupedResult>& results);

std::string GroupTableMarkdown(const std::vector<GroupSummary>& rows);
std::string GroupTableCsv(const std::vector<GroupSummary>& rows);

}  // namespace uafusion
