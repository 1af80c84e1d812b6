// Fuzz target: the KITTI odometry reader (io/dataset_readers.h). Input: the spec's options,
// calib.txt and poses.txt, NUL-separated.
#include "tests/fuzz/fuzz_util.h"
#include "uafusion/io/dataset_readers.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = uafusion::fuzz;
  const auto parts = fz::SplitInput(data, size, 3);
  fz::WriteScratch("kitti/calib.txt", parts[1]);
  fz::WriteScratch("kitti/poses.txt", parts[2]);
  std::string error;
  const auto pairs =
      uafusion::ReadDataset("kitti:" + (fz::ScratchDir() / "kitti").string() + parts[0], &error);
  if (pairs) fz::ExpectSane(*pairs);
  return 0;
}
