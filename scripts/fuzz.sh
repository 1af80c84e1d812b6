#!/usr/bin/env bash
# Coverage-guided fuzzing of every parser of outside bytes (tests/fuzz/), with libFuzzer and
# AddressSanitizer + UndefinedBehaviorSanitizer, built with Debian's clang in its own folder.
#   scripts/fuzz.sh [RUNS] [TARGET...]      RUNS executions per target (default 1000000)
# Environment: FUZZ_BUILD (build folder, default build-fuzz), FUZZ_TORCH=ON to add the model and
# network-config targets (a LibTorch build), FUZZ_JOBS (targets run at once, default nproc),
# FUZZ_SECONDS (stop a target after this long even short of RUNS; default 0, no limit),
# FUZZ_OPT (the compile flags, default "-O2 -g -DNDEBUG"; "-O1 -g1 -DNDEBUG" halves a LibTorch
# build, whose full test suite then runs under the same sanitizers: ctest --test-dir FUZZ_BUILD),
# FUZZ_FORK (targets run in libFuzzer's fork mode with -ignore_crashes, default demon_h5: the
# DeMoN files are foreign and libhdf5 1.10 crashes on some damaged ones, a crash the product
# guards with a child process; fork mode goes on past each, keeps it, and counts it).
# Each target works on a copy of its seed corpus (FUZZ_BUILD/corpus/T, kept between runs, so a
# later run starts from what the last one found); a crash leaves FUZZ_BUILD/crashes/T/crash-* and
# the script exits non-zero. The summary line per target gives its executions and crashes.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-1000000}
shift || true
dir=${FUZZ_BUILD:-build-fuzz}
torch=${FUZZ_TORCH:-OFF}
jobs=${FUZZ_JOBS:-$(nproc)}
seconds=${FUZZ_SECONDS:-0}
fork_targets=" ${FUZZ_FORK-demon_h5} "
command -v clang++ >/dev/null || { echo "fuzz: clang++ is needed (apt-get install clang)"; exit 2; }
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="${FUZZ_OPT:--O2 -g -DNDEBUG}" \
  -DUAFUSION_FUZZ=ON -DUAFUSION_WITH_TORCH="$torch" -DUAFUSION_BUILD_BENCH=OFF -DUAFUSION_PYTHON=OFF -DUAFUSION_PCH=OFF \
  -DUAFUSION_SANITIZE=address,undefined,float-cast-overflow > "$dir.configure.log" && mv "$dir.configure.log" "$dir/configure.log"
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(npy npz_matches match_text pairs_file tum kitti colmap scannet_banet demon_h5
           training_cache sigma_correction image_file)
  [ "$torch" = ON ] && targets+=(net_config model)
fi
cmake --build "$dir" -j"$(nproc)" --target "${targets[@]/#/fuzz_}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
fuzz_one() {
  local t=$1 corpus="$dir/corpus/$1" crashes="$dir/crashes/$1"
  mkdir -p "$corpus" "$crashes"
  cp -n tests/fuzz/corpus/"$t"/* "$corpus"/
  local start=$SECONDS rc=0 extra=() asan=$ASAN_OPTIONS
  # libhdf5 (not ours) keeps allocations across inputs (its free lists) that LeakSanitizer,
  # checking after each input, reports as leaks that do not reproduce on the input alone; and its
  # metadata cache mallocs whatever size a damaged file claims, then handles malloc's NULL. So
  # there: no leak check, and a huge malloc returns NULL as it does in a release build.
  case $t in demon_h5 | training_cache)
    extra+=(-detect_leaks=0 -malloc_limit_mb=1048576)
    asan=${asan/allocator_may_return_null=0/allocator_may_return_null=1}
    asan=${asan/detect_leaks=1/detect_leaks=0} ;;  # also at exit: libhdf5's global state
  esac
  local fork=0
  [[ $fork_targets == *" $t "* ]] && fork=1 && extra+=(-fork=1 -ignore_crashes=1)
  # -rss_limit_mb and -malloc_limit_mb: a claimed size that would exhaust memory is a finding.
  ASAN_OPTIONS=$asan "$dir/tests/fuzz/fuzz_$t" "$corpus" -runs="$runs" -seed=1 -max_len=1048576 -timeout=20 \
    -rss_limit_mb=4096 -malloc_limit_mb=2048 -artifact_prefix="$crashes/" -print_final_stats=1 \
    -max_total_time="$seconds" "${extra[@]}" \
    > "$dir/fuzz_$t.log" 2>&1 || rc=$?
  local execs
  if ((fork)); then  # the fork-mode status lines: "#N: cov: ... oom/timeout/crash: a/b/c ..."
    execs=$(sed -n 's/^#\([0-9]*\): cov:.*/\1/p' "$dir/fuzz_$t.log" | tail -1)
  else
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/fuzz_$t.log" | tail -1)
  fi
  echo "fuzz $t: ${execs:-?} executions in $((SECONDS - start)) s, rc $rc, $(ls "$crashes" | wc -l) crash files$( ((fork)) && echo ' (fork mode: the run went on past each)')"
  ((fork)) && { where_crashed "$t" "$crashes" "$asan" || rc=1; }
  return $rc
}
# Replays each crash file of a fork-mode target and names the first frame of its stack that is in
# libhdf5 or in this project's code; a crash in ours fails the run (libhdf5's are kept and named).
where_crashed() {
  local t=$1 crashes=$2 asan=$3 ok=0 c first
  for c in "$crashes"/crash-*; do
    [ -e "$c" ] || continue
    first=$(ASAN_OPTIONS=$asan "$dir/tests/fuzz/fuzz_$t" "$c" 2>&1 |
      awk -v src="$PWD/" '/^ *#[0-9]+ / && (/libhdf5/ || index($0, src "src/") || index($0, src "tests/")) \
        { sub(/^ *#[0-9]+ 0x[0-9a-f]+ (in )?/, ""); sub(/ \(BuildId.*/, ""); print; exit }')
    echo "  $(basename "$c"): first frame ${first:-none (no stack: it did not crash again)}"
    [[ $first == *libhdf5* ]] || ok=1
  done
  return $ok
}
export -f fuzz_one where_crashed
export dir runs seconds fork_targets
printf '%s\n' "${targets[@]}" | xargs -P "$jobs" -I{} bash -c 'fuzz_one {}'
