#include "uafusion/util/hash.h"

namespace uafusion {

uint64_t MixHash(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

double HashUnit(uint64_t h) { return (h >> 11) * (1.0 / 9007199254740992.0); }

}  // namespace uafusion
