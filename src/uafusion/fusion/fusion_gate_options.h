// The options of the fusion's consistency gate (fusion_gate.h), plain data so that the network's
// configuration (net/net_config.h) carries them without LibTorch.
#pragma once

#include <string>

#include "uafusion/util/enum_strings.h"

namespace uafusion {

enum class FusionGate {
  kNone,       // the paper's plain Bayes fusion
  kPair,       // one test per pair: sum of the five chi2 against the chi-square(5) quantile
  kParameter,  // one test per parameter: chi2_k against the chi-square(1) quantile
};
inline constexpr EnumTable<FusionGate, 3> kFusionGateNames = {
    {{FusionGate::kNone, "none"}, {FusionGate::kPair, "pair"}, {FusionGate::kParameter, "parameter"}}};
std::string ToString(FusionGate g);

struct FusionGateOptions {
  FusionGate mode = FusionGate::kPair;  // pair: all-or-nothing, so a pose is never half-fused
  double probability = 0.99;  // a consistent network is rejected with 1 - this chance (Gaussian)
  bool choose_minimum = false;  // where geometry has more than one likely minimum (the planar
                                // twin), fuse with the one the network makes likeliest
                                // (minimum_choice.h); off: no gain with the shipped network
                                // (docs/results.md), whose rotation cannot tell twins apart
  bool own_minimum_sigma = true;  // where geometry has more than one likely minimum, fuse (and
                                  // gate) against that minimum's own first-order sigma, and widen
                                  // the fused sigma by the mixture's spread afterwards
                                  // (minimum_choice.h); off: against the mixture's sigma, which
                                  // lets the network pull the pose between the twins (measured
                                  // worse, docs/results.md)

  double Threshold() const;  // the chi-square quantile the statistic is compared with
  void Check() const;        // throws std::invalid_argument
};

}  // namespace uafusion
