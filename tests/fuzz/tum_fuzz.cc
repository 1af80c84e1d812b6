// Fuzz target: the TUM RGB-D reader (io/dataset_readers.h). Input: the spec's options (e.g.
// ",gap=2,stride=3"), rgb.txt and groundtruth.txt, NUL-separated.
#include "tests/fuzz/fuzz_util.h"
#include "uafusion/io/dataset_readers.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = uafusion::fuzz;
  const auto parts = fz::SplitInput(data, size, 3);
  // The folder name tells the reader the camera (freiburg1), as TUM's sequences are named.
  const std::string dir = "rgbd_dataset_freiburg1_fuzz";
  fz::WriteScratch(dir + "/rgb.txt", parts[1]);
  fz::WriteScratch(dir + "/groundtruth.txt", parts[2]);
  std::string error;
  const auto pairs =
      uafusion::ReadDataset("tum:" + (fz::ScratchDir() / dir).string() + parts[0], &error);
  if (pairs) fz::ExpectSane(*pairs);
  return 0;
}
