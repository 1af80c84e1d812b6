#include "labelled_pairs.h"

#include <fmt/format.h>

#include "commands.h"
#include "uafusion/io/dataset_readers.h"

namespace uafusion::cli {

std::vector<PairRecord> ReadLabelledPairs(const std::string& pairs_file, const std::string& dataset,
                                          int max_pairs, const std::string& command) {
  if (pairs_file.empty() == dataset.empty())
    throw CommandError("give exactly one of --pairs and --dataset");
  const std::string source = pairs_file.empty() ? dataset : pairs_file;
  std::string err;
  auto pairs = pairs_file.empty() ? ReadDataset(dataset, &err) : ReadPairsFile(pairs_file, &err);
  if (!pairs) throw CommandError(err);
  for (const PairRecord& p : *pairs)
    if (!p.has_intrinsics || !p.has_ground_truth)
      throw CommandError(
          fmt::format("{}:{}: {} needs K0, K1 and T_0to1 on every line", source, p.line, command));
  if (pairs->empty()) throw CommandError(source + ": no pairs");
  if (max_pairs > 0 && static_cast<int>(pairs->size()) > max_pairs) pairs->resize(max_pairs);
  return *pairs;
}

}  // namespace uafusion::cli
