#include "uafusion/eval/grouped_summary.h"

#include <gtest/gtest.h>

namespace uafusion {
namespace {

GroupedResult Result(std::vector<std::string> groups, double t_deg, bool failed = false) {
  GroupedResult r;
  r.groups = std::move(groups);
  r.method = "geometric";
  r.errors.rot_deg = 1.0;
  r.errors.trans_deg = t_deg;
  r.failed = failed;
  return r;
}

TEST(GroupedSummary, SeparateGroupingsCountEachPairOnceInAll) {
  // Two groupings (preset;motion): every pair is in one subset of each and once in "all".
  const std::vector<GroupedResult> results = {Result({"indoor", "sideways"}, 2.0),
                                              Result({"planar", "sideways"}, 4.0),
                                              Result({"indoor", "forward"}, 180.0, true)};
  const std::vector<GroupSummary> rows = SummarizeGroups(results);
  std::vector<std::string> order;
  for (const GroupSummary& s : rows) order.push_back(s.group);
  // "all", then the first grouping in name order, then the second's.
  EXPECT_EQ(order, (std::vector<std::string>{"all", "indoor", "planar", "forward", "sideways"}));
  EXPECT_EQ(rows[0].errors.pairs, 3);
  EXPECT_EQ(rows[0].errors.failures, 1);
  EXPECT_NEAR(rows[0].errors.trans_err_mean, (2.0 + 4.0 + 180.0) / 3, 1e-12);
  EXPECT_EQ(rows[1].errors.pairs, 2);  // indoor
  EXPECT_EQ(rows[1].errors.failures, 1);
  EXPECT_EQ(rows[4].errors.pairs, 2);  // sideways
  EXPECT_NEAR(rows[4].errors.trans_err_mean, 3.0, 1e-12);
  EXPECT_NE(GroupTableMarkdown(rows).find("| sideways | geometric | 2 | 0 |"), std::string::npos);
}

}  // namespace
}  // namespace uafusion
