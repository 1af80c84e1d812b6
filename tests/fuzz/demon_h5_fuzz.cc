// Fuzz target: DeMoN's test h5 (io/demon_h5.h): the pairs, then each view's image and depth.
#include "tests/fuzz/fuzz_util.h"
#include "uafusion/io/demon_h5.h"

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
