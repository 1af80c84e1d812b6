// Fuzz target: the geometric sigma correction file (io/sigma_correction_file.h). The bytes are
// loaded as a file (the checksum refuses nearly all of them), then, when they are a JSON object,
// given their correct checksum and read again, so that the fields behind the checksum are fuzzed
// too.
#include "tests/fuzz/fuzz_util.h"
#include "uafusion/io/sigma_correction_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fz = uafusion::fuzz;
  const std::string bytes = fz::AsString(data, size);
  std::string error;
  uafusion::LoadSigmaCorrection(fz::WriteScratch("sigma.json", bytes), &error);
  nlohmann::json j = nlohmann::json::parse(bytes, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return 0;
  j["sha256"] = uafusion::SigmaCorrectionDigest(j);
  const auto c = uafusion::LoadSigmaCorrection(fz::WriteScratch("signed.json", j.dump()), &error);
  if (c) c->Check();  // throws (a finding) if a loaded correction is not usable
  return 0;
}
