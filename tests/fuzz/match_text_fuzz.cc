// Fuzz target: the plain-text match file, "x0 y0 x1 y1 [score]" a line (features/match_import.h).
#include "tests/fuzz/fuzz_util.h"
#include "uafusion/features/match_import.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path =
      uafusion::fuzz::WriteScratch("matches.txt", uafusion::fuzz::AsString(data, size));
  std::string error;
  const auto m = uafusion::ImportMatches(path, &error);
  if (m) uafusion::fuzz::ExpectSane(*m);
  return 0;
}
