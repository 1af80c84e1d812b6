// Fuzz target: SuperGlue's match .npz (zip of .npy: keypoints0/1, matches, match_confidence), as
// `pose --matches F.npz` reads it (features/match_import.h).
#include "tests/fuzz/fuzz_util.h"
#include "uafusion/features/match_import.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path =
      uafusion::fuzz::WriteScratch("matches.npz", uafusion::fuzz::AsString(data, size));
  std::string error;
  const auto m = uafusion::ImportMatches(path, &error);
  if (m) uafusion::fuzz::ExpectSane(*m);
  return 0;
}
