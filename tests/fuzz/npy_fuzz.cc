// Fuzz target: one .npy array held in memory (features/npz_reader.h, ParseNpy).
#include "tests/fuzz/fuzz_util.h"
#include "uafusion/features/npz_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string error;
  const auto a = uafusion::ParseNpy(uafusion::fuzz::AsString(data, size), &error);
  if (a && a->data.size() != a->NumElements()) __builtin_trap();  // a parse never lies on size
  return 0;
}
