// The labelled pairs a command reads from --pairs FILE or --dataset SPEC: every one with
// intrinsics and ground truth (what eval and calibrate score against).
#pragma once

#include <string>
#include <vector>

#include "uafusion/io/pairs_file.h"

namespace uafusion::cli {

// Exactly one of pairs_file and dataset is non-empty. At most max_pairs pairs (0: all). Throws
// CommandError naming the source (and the line) when it cannot be read, is empty, or a pair lacks
// K0, K1 or the ground truth; `command` names who needs them.
std::vector<PairRecord> ReadLabelledPairs(const std::string& pairs_file, const std::string& dataset,
                                          int max_pairs, const std::string& command);

}  // namespace uafusion::cli
