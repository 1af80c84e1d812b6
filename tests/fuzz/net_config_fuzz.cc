// Fuzz target: the network config JSON a model file carries (net/net_config.h), read the way
// LoadModel reads it: a parse, NetConfigFromJson, then the config's Check().
#include "tests/fuzz/fuzz_util.h"
#include "uafusion/net/net_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const nlohmann::json j =
      nlohmann::json::parse(uafusion::fuzz::AsString(data, size), nullptr, false);
  if (j.is_discarded()) return 0;
  try {
    uafusion::NetConfigFromJson(j).Check();
  } catch (const std::exception&) {
    // The documented outcome of a bad config: LoadModel turns it into its one-line error.
  }
  return 0;
}
