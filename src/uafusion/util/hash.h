// Stateless hashing for seeds and procedural noise: pure functions of their input, so every
// seeded stream (rendering, epoch orders, subsets) is reproducible on any machine.
#pragma once

#include <cstdint>

namespace uafusion {

uint64_t MixHash(uint64_t x);  // splitmix64's finalizer: a bijection that mixes every bit
double HashUnit(uint64_t h);   // the top 53 bits of h as a double in [0, 1)

}  // namespace uafusion
