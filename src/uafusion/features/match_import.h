// Correspondences from another matcher (SuperGlue, LightGlue, LoFTR, ...).
//   - plain text: one "x0 y0 x1 y1 [score]" line per match, pixels, '#' starts a comment;
//   - SuperGlue's match_pairs.py .npz: keypoints0 (N x 2), keypoints1 (M x 2), matches (N, index
//     into keypoints1 or -1), match_confidence (N, optional).
// The format is chosen by the file extension (.npz, else text).
#pragma once

#include <optional>
#include <string>

#include "uafusion/features/correspondences.h"

namespace uafusion {

// nullopt with *error naming the file (and line) on unreadable or malformed input.
std::optional<Correspondences> ImportMatches(const std::string& path, std::string* error);
std::optional<Correspondences> ReadMatchesText(const std::string& path, std::string* error);
std::optional<Correspondences> ReadMatchesNpz(const std::string& path, std::string* error);

}  // namespace uafusion
