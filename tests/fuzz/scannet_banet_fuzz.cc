// Fuzz target: BA-Net's ScanNet split reader (io/scannet_banet.h). Input: the list, the two pose
// files of scene0000_00 (frames 0 and 10) and its intrinsic_depth.txt, NUL-separated.
#include "tests/fuzz/fuzz_util.h"
#include "uafusion/io/dataset_readers.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = uafusion::fuzz;
  const auto parts = fz::SplitInput(data, size, 4);
  const std::string list = fz::WriteScratch("banet/list.txt", parts[0]);
  fz::WriteScratch("banet/root/scene0000_00/pose/0.txt", parts[1]);
  fz::WriteScratch("banet/root/scene0000_00/pose/10.txt", parts[2]);
  fz::WriteScratch("banet/root/scene0000_00/intrinsic/intrinsic_depth.txt", parts[3]);
  std::string error;
  const auto pairs = uafusion::ReadDataset(
      "scannet-banet:" + list + ",root=" + (fz::ScratchDir() / "banet/root").string(), &error);
  if (pairs) fz::ExpectSane(*pairs);
  return 0;
}
