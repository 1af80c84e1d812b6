// Fuzz target: the HDF5 training cache reader (data/training_cache.h): open, then read each row.
#include <algorithm>

#include "tests/fuzz/fuzz_util.h"
#include "uafusion/data/training_cache.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = uafusion::fuzz;
  const std::string path = fz::WriteScratch("cache.h5", fz::AsString(data, size));
  std::string error;
  auto reader = uafusion::TrainingCacheReader::Open(path, &error);
  if (!reader) return 0;
  const int64_t rows = std::min<int64_t>(reader->size(), 8);
  for (int64_t i = 0; i < rows; ++i) reader->Read(i, &error);
  return 0;
}
