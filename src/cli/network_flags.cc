#include "network_flags.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "commands.h"
#include "shipped_files.h"

namespace uafusion::cli {

namespace fs = std::filesystem;

std::string DefaultModelPath() { return FindShippedFile("uafusion_default.pt", "UAFUSION_MODEL"); }

void AddGateFlags(CLI::App* sub, GateFlags* flags) {
  sub->add_option("--gate", flags->mode,
                  "Consistency gate of the fusion: none (the paper's plain Bayes), pair or "
                  "parameter (reject a network that disagrees with geometry beyond their joint "
                  "sigma); default: the model's")
      ->check(CLI::IsMember({"none", "pair", "parameter"}));
  sub->add_option("--gate-probability", flags->probability,
                  "Chi-square probability of the gate's threshold (default: the model's)")
      ->check(CLI::Range(0.5, 0.999999999));
}

void AddMinimumFlag(CLI::App* sub, GateFlags* flags) {
  sub->add_option("--geometric-minimum", flags->minimum,
                  "Where geometry has more than one likely minimum (the planar twin): choose (fuse "
                  "with the one the network makes likeliest) or reported (with the solver's own); "
                  "default: the model's")
      ->check(CLI::IsMember({"choose", "reported"}));
  sub->add_option("--minimum-sigma", flags->minimum_sigma,
                  "Where geometry has more than one likely minimum: own (fuse against that "
                  "minimum's own sigma, then widen the fused sigma by the others) or mixture "
                  "(against the mixture's spread about it); default: the model's")
      ->check(CLI::IsMember({"own", "mixture"}));
}

#ifdef UAFUSION_WITH_TORCH

PoseNet LoadNetworkOrThrow(const std::string& path, const GateFlags& flags) {
  std::string err;
  auto net = LoadModel(path.empty() ? DefaultModelPath() : path, &err);
  if (!net) throw CommandError(err);
  FusionGateOptions gate = (*net)->config().gate;
  if (!flags.mode.empty()) gate.mode = *EnumFromString(kFusionGateNames, flags.mode);
  if (flags.probability > 0.0) gate.probability = flags.probability;
  if (!flags.minimum.empty()) gate.choose_minimum = flags.minimum == "choose";
  if (!flags.minimum_sigma.empty()) gate.own_minimum_sigma = flags.minimum_sigma == "own";
  (*net)->set_gate(gate);
  return *net;
}

#endif

}  // namespace uafusion::cli
