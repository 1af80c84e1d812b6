// Fuzz target: the HDF5 training cache reader (data/training_cache.h): open, then read each row.
#include <algorithm>

#include "tests/fuzz/fuzz_util.h"
#include "uafusion/data/training_cache.h"

#include <hdf5.h>

// Each file open callocs libhdf5's metadata cache (about 0.5 MB). Its free list for blocks that
// size is capped, so the block goes back to malloc, and under ASan every open then maps and
// faults in fresh pages: two thirds of the run time. Without the caps libhdf5 reuses the block,
// about 4x the executions a second; what the parser reads is the same.
static const bool kReuseHdf5Blocks = H5set_free_list_limits(-1, -1, -1, -1, -1, -1) >= 0;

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
