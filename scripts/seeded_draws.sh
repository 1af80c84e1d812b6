#!/usr/bin/env bash
# Do GCC and clang draw the same seeded problems and build the same seeded network? C++ leaves the
# order of a call's arguments unspecified, and GCC and clang differ (util/random.h, net/mlp.h), so
# one draw a statement is the rule. Against the GCC build BUILD (default build), this builds
#   scripts/seeded_draws_dump.cc  the generators' output (data/synthetic_two_view,
#                                 correspondence_generator, scene_presets, util/random.h)
#   scripts/seeded_init_dump.cc   a seeded PoseNet's parameters (net/pose_net, point_encoders,
#                                 resnet, mlp), when BUILD has LibTorch
# once as they are and once with those sources compiled by clang++, runs both, and exits 1 where a
# hash differs. BUILD/seeded_draws.gcc.txt stays: keep one from before a change to a generator or a
# network and diff it with the one after, to show that the change moves no number.
#   scripts/seeded_draws.sh [BUILD]
set -euo pipefail
cd "$(dirname "$0")/.."
build=$(realpath "${1:-build}")
command -v clang++ > /dev/null || { echo "seeded_draws: clang++ is needed (apt-get install clang)"; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# build_pair NAME TEST DUMP SOURCES...: TEST's compile flags and link line (less the test itself)
# build DUMP twice: $tmp/NAME.gcc, and $tmp/NAME.clang with SOURCES compiled by clang (its objects
# come first, so they replace the GCC library's).
build_pair() {
  local name=$1 test=$2 dump=$3 ref=$build/tests/CMakeFiles/$2.dir
  shift 3
  local libs inc defs objs=() f
  libs=$(sed -e 's|^[^ ]* -O3 -DNDEBUG ||' -e 's|CMakeFiles/[^ ]*\.o||' -e "s|-o $test||" \
    -e 's|[^ ]*libgtest_main\.a||' -e 's|"||g' -e "s|\.\./|$build/|g" "$ref/link.txt")
  read -r -a inc <<< "$(sed -n 's/^CXX_INCLUDES = //p' "$ref/flags.make")"
  read -r -a defs <<< "$(sed -n 's/^CXX_DEFINES = //p' "$ref/flags.make" | sed 's/-DUAFUSION_FUZZ_CORPUS=[^ ]*//')"
  local flags=(-O2 -DNDEBUG -std=gnu++17 -D_GLIBCXX_USE_CXX11_ABI=1 "${defs[@]}" "${inc[@]}")
  g++ "${flags[@]}" "$dump" -o "$tmp/$name.gcc" $libs
  for f in "$@"; do
    clang++ "${flags[@]}" -c "$f" -o "$tmp/$name.$(basename "$f" .cc).o"
    objs+=("$tmp/$name.$(basename "$f" .cc).o")
  done
  clang++ "${flags[@]}" -c "$dump" -o "$tmp/$name.dump.o"
  g++ "$tmp/$name.dump.o" "${objs[@]}" -o "$tmp/$name.clang" $libs
}

[ -f "$build/tests/CMakeFiles/correspondence_generator_test.dir/link.txt" ] ||
  { echo "seeded_draws: build $build first, with its tests"; exit 2; }
build_pair draws correspondence_generator_test scripts/seeded_draws_dump.cc \
  src/uafusion/data/{synthetic_two_view,correspondence_generator,scene_presets}.cc
runs=(draws)
if [ -f "$build/tests/CMakeFiles/pose_net_test.dir/link.txt" ]; then
  build_pair init pose_net_test scripts/seeded_init_dump.cc \
    src/uafusion/net/{pose_net,point_encoders,resnet,mlp}.cc
  runs+=(init)
fi
: > "$build/seeded_draws.gcc.txt"
: > "$build/seeded_draws.clang.txt"
for r in "${runs[@]}"; do
  "$tmp/$r.gcc" >> "$build/seeded_draws.gcc.txt"
  "$tmp/$r.clang" >> "$build/seeded_draws.clang.txt"
done
if diff "$build/seeded_draws.gcc.txt" "$build/seeded_draws.clang.txt"; then
  echo "seeded_draws: GCC and clang give the same $(wc -l < "$build/seeded_draws.gcc.txt") cases"
else
  echo "seeded_draws: GCC (<) and clang (>) give different numbers"
  exit 1
fi
