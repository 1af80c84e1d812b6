// Fuzz target: the model loader (net/model_io.h): a LibTorch archive (zip + pickle) with the
// config JSON, the calibration and the parameters, verified by its SHA-256.
#include "tests/fuzz/fuzz_util.h"
#include "uafusion/net/model_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = uafusion::fuzz;
  std::string error;
  uafusion::LoadModel(fz::WriteScratch("model.pt", fz::AsString(data, size)), &error);
  return 0;
}
