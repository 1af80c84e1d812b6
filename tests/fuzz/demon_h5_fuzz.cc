// Fuzz target: DeMoN's test h5 (io/demon_h5.h): the pairs, then each view's image and depth.
#include "tests/fuzz/fuzz_util.h"
#include "uafusion/io/demon_h5.h"

#include <hdf5.h>

// Each file open callocs libhdf5's metadata cache (about 0.5 MB). Its free list for blocks that
// size is capped, so the block goes back to malloc, and under ASan every open then maps and
// faults in fresh pages: two thirds of the run time. Without the caps libhdf5 reuses the block,
// about 4x the executions a second; what the parser reads is the same.
static const bool kReuseHdf5Blocks = H5set_free_list_limits(-1, -1, -1, -1, -1, -1) >= 0;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = uafusion::fuzz;
  const std::string path = fz::WriteScratch("demon.h5", fz::AsString(data, size));
  std::string error;
  const auto pairs = uafusion::ReadDemonH5(path, &error);
  if (!pairs) return 0;
  fz::ExpectSane(*pairs);
  for (const uafusion::PairRecord& r : *pairs) {
    for (const std::string& view : {r.image0, r.image1}) {
      uafusion::ReadDemonImage(path, view, &error);
      uafusion::ReadDemonDepth(path, view, &error);
    }
  }
  return 0;
}
