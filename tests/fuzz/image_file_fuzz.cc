// Fuzz target: the image container check run before every decode (features/image_file_check.h),
// then OpenCV's decoder on what it passes, as ReadImage does.
#include <opencv2/imgcodecs.hpp>

#include "tests/fuzz/fuzz_util.h"
#include "uafusion/features/image_file_check.h"
#include "uafusion/features/image_loading.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = uafusion::fuzz;
  const std::string bytes = fz::AsString(data, size);
  uafusion::ImageBytesProblem(bytes);
  std::string error;
  uafusion::ReadImage(fz::WriteScratch("image", bytes), &error);
  return 0;
}
