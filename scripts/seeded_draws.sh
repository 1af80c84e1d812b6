#!/usr/bin/env bash
# Do GCC and clang draw the same seeded problems? C++ leaves the order of a call's arguments
# unspecified, and GCC and clang differ (util/random.h), so one draw a statement is the rule in the
# generators. This builds scripts/seeded_draws_dump.cc against the GCC build BUILD (default build),
# once as it is and once with the generators' sources (data/synthetic_two_view,
# correspondence_generator, scene_presets, with util/random.h) compiled by clang++, runs both, and
# exits 1 where a hash differs. BUILD/seeded_draws.gcc.txt stays: keep one from before a change to a
# generator and diff it with the one after, to show the change moves no number.
#   scripts/seeded_draws.sh [BUILD]
set -euo pipefail
cd "$(dirname "$0")/.."
build=$(realpath "${1:-build}")
ref=$build/tests/CMakeFiles/correspondence_generator_test.dir
[ -f "$ref/link.txt" ] || { echo "seeded_draws: build $build first (its tests: $ref/link.txt)"; exit 2; }
command -v clang++ > /dev/null || { echo "seeded_draws: clang++ is needed (apt-get install clang)"; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# The test's own link line without the test: every library and dependency of data/, in order.
libs=$(sed -e 's|^[^ ]* -O3 -DNDEBUG ||' -e 's|CMakeFiles/[^ ]*\.o||' -e 's|-o correspondence_generator_test||' \
  -e 's|[^ ]*libgtest_main\.a||' -e "s|\.\./|$build/|g" "$ref/link.txt")
read -r -a inc <<< "$(sed -n 's/^CXX_INCLUDES = //p' "$ref/flags.make")"
flags=(-O2 -DNDEBUG -std=gnu++17 -DGFLAGS_IS_A_DLL=0 -DGLOG_CUSTOM_PREFIX_SUPPORT "${inc[@]}")
g++ "${flags[@]}" scripts/seeded_draws_dump.cc -o "$tmp/gcc" $libs
objs=()
for f in synthetic_two_view correspondence_generator scene_presets; do
  clang++ "${flags[@]}" -c "src/uafusion/data/$f.cc" -o "$tmp/$f.o"
  objs+=("$tmp/$f.o")
done
clang++ "${flags[@]}" -c scripts/seeded_draws_dump.cc -o "$tmp/dump.o"
g++ "$tmp/dump.o" "${objs[@]}" -o "$tmp/clang" $libs  # clang's objects first: they replace GCC's
"$tmp/gcc" > "$build/seeded_draws.gcc.txt"
"$tmp/clang" > "$build/seeded_draws.clang.txt"
if diff "$build/seeded_draws.gcc.txt" "$build/seeded_draws.clang.txt"; then
  echo "seeded_draws: GCC and clang draw the same $(wc -l < "$build/seeded_draws.gcc.txt") cases"
else
  echo "seeded_draws: GCC (<) and clang (>) draw different numbers"
  exit 1
fi
