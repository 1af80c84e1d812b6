#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer (with float-cast-overflow,
# which GCC's "undefined" group leaves out) and leak detection, in its own build folder.
#   scripts/sanitize.sh [BUILD_DIR] [torch]
# Without "torch" it builds the geometric core only (UAFUSION_WITH_TORCH=OFF: LibTorch's own
# allocations are not what is tested, and the build is much shorter); with it, everything.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build-asan}
torch=OFF
[[ "${2:-}" == torch ]] && torch=ON
# -O1 -g1: what ASan's documentation recommends, and a third faster to compile than -O2 -g (CI time).
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DUAFUSION_WITH_TORCH=$torch \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DUAFUSION_BUILD_BENCH=OFF -DUAFUSION_PYTHON=OFF -DUAFUSION_SANITIZE=address,undefined,float-cast-overflow
cmake --build "$dir" -j"$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$PWD/scripts/lsan.supp:print_suppressions=0
ctest --test-dir "$dir" --output-on-failure -j2
