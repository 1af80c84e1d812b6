// uafusion model M.pt [--write OUT.pt]: what a model file holds (its config, its sigma
// calibration, whether its checksum is there and matches); --write saves it again, with a checksum.
#include <fmt/format.h>

#include <iostream>

#include "commands.h"
#include "network_flags.h"
#include "uafusion/net/model_io.h"

namespace uafusion::cli {

namespace {

struct ModelArgs {
  std::string model, write;
};

int Run(const ModelArgs& a) {
  const std::string path = a.model.empty() ? DefaultModelPath() : a.model;
  const std::string stored = StoredModelDigest(path);
  PoseNet net = LoadNetworkOrThrow(path);  // refuses a checksum that does not match
  std::cout << path << "\n"
            << "sha256: "
            << (stored.empty() ? "none (written before checksums; --write adds one)"
                               : stored + " (matches the contents)")
            << "\nconfig: " << ToJson(net->config()).dump() << "\n";
  if (net->calibration())
    std::cout << fmt::format("sigma calibration: {} pairs of {}\n", net->calibration()->fit_pairs,
                             net->calibration()->source);
  else
    std::cout << "sigma calibration: none\n";
  if (!a.write.empty()) {
    std::string err;
    if (!SaveModel(net, a.write, &err)) throw CommandError(err);
    std::cout << "wrote " << a.write << " (sha256 " << StoredModelDigest(a.write) << ")\n";
  }
  return 0;
}

}  // namespace

void AddModelCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<ModelArgs>();
  CLI::App* sub = app.add_subcommand(
      "model", "Show a model file's config, calibration and checksum; --write saves it again");
  sub->add_option("MODEL", args->model, "Model file (default: " + DefaultModelPath() + ")");
  sub->add_option("--write", args->write, "Save the loaded model here (with a checksum)");
  sub->callback([args, exit_code] { *exit_code = Run(*args); });
}

}  // namespace uafusion::cli
