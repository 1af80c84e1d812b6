// A loop over independent items on a few threads, for work whose outcome must not depend on the
// thread count: each index runs exactly once and writes only its own slot, and the caller reads
// the slots in index order afterwards.
#pragma once

#include <cstdint>
#include <functional>

namespace uafusion {

// Runs fn(i) for every i in [0, n) on min(num_threads, n) threads, the caller's among them
// (num_threads <= 1: in order on the caller's thread, no thread started). The first exception
// any fn throws is rethrown here once every thread has stopped; the items not yet started then
// do not run.
void ParallelFor(int64_t n, int num_threads, const std::function<void(int64_t)>& fn);

}  // namespace uafusion
