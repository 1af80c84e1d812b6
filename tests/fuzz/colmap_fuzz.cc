// Fuzz target: the COLMAP text-model reader (io/dataset_readers.h). Input: the spec's options,
// cameras.txt, images.txt and a "name0 name1" pairs list (used when the options say pairs=),
// NUL-separated. "@PAIRS@" in the options stands for that list's path.
#include "tests/fuzz/fuzz_util.h"
#include "uafusion/io/dataset_readers.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = uafusion::fuzz;
  const auto parts = fz::SplitInput(data, size, 4);
  fz::WriteScratch("colmap/sparse/cameras.txt", parts[1]);
  fz::WriteScratch("colmap/sparse/images.txt", parts[2]);
  fz::WriteScratch("colmap/sparse/pairs.txt", parts[3]);
  std::filesystem::create_directories(fz::ScratchDir() / "colmap/images");
  std::string options = parts[0];
  if (const size_t at = options.find("@PAIRS@"); at != std::string::npos)
    options.replace(at, 7, (fz::ScratchDir() / "colmap/sparse/pairs.txt").string());
  std::string error;
  const auto pairs = uafusion::ReadDataset(
      "colmap:" + (fz::ScratchDir() / "colmap/sparse").string() + options, &error);
  if (pairs) fz::ExpectSane(*pairs);
  return 0;
}
