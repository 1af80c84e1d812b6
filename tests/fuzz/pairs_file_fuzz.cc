// Fuzz target: the SuperGlue / LoFTR pairs file (io/pairs_file.h).
#include "tests/fuzz/fuzz_util.h"
#include "uafusion/io/pairs_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path =
      uafusion::fuzz::WriteScratch("pairs.txt", uafusion::fuzz::AsString(data, size));
  std::string error;
  const auto pairs = uafusion::ReadPairsFile(path, &error);
  if (pairs) uafusion::fuzz::ExpectSane(*pairs);
  return 0;
}
