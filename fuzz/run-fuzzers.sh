#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, in BUILD_DIR) and runs each one from its
# seed corpus (fuzz/corpus/<target>, copied: the repository's seeds stay as
# they are) with its dictionary, then prints one line per target: executions,
# seconds, executions per second. Exits non-zero when any target crashes,
# leaks, hangs or runs out of memory; the input that did it is kept in
# BUILD_DIR/fuzz-artifacts/<target>/.
#
# Usage: fuzz/run-fuzzers.sh BUILD_DIR LIBFUZZER_ARGS...
#   e.g. fuzz/run-fuzzers.sh build-fuzz -max_total_time=60
#        fuzz/run-fuzzers.sh build-fuzz -runs=10000000
# FUZZ_TARGETS="request config" runs only those targets.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:?usage: fuzz/run-fuzzers.sh BUILD_DIR LIBFUZZER_ARGS...}
shift
targets=${FUZZ_TARGETS:-request config recording_json frames_line frame_image}

if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPROBELESS_BUILD_FUZZ=ON \
    -DPROBELESS_BUILD_TESTS=OFF -DPROBELESS_BUILD_BENCH=OFF >/dev/null
fi
cmake --build "$build" --target fuzzers -j2 >/dev/null

dictionary() {
  case $1 in
    request) echo fuzz/dict/request.dict ;;
    config) echo fuzz/dict/config.dict ;;
    *) echo fuzz/dict/recording.dict ;;
  esac
}

# One target, start to verdict; its summary line goes to $build/fuzz-work/$t.summary.
fuzz_one() {
  local t=$1
  shift
  local work="$build/fuzz-work/$t" artifacts="$build/fuzz-artifacts/$t"
  rm -rf "$work"
  mkdir -p "$work" "$artifacts"
  cp fuzz/corpus/"$t"/* "$work"/
  local log="$build/fuzz-work/$t.log" status=ok start
  start=$(date +%s)
  # OpenCV reports each corrupt PNG on stderr; only libFuzzer's lines matter.
  # -timeout: an input taking 10 s is a hang (the parsers take microseconds).
  if ! "$build/fuzz/fuzz_$t" -timeout=10 "$@" -dict="$(dictionary "$t")" -print_final_stats=1 \
       -artifact_prefix="$artifacts/" "$work" >"$log" 2>&1; then
    status=FAILED
    grep -E "ERROR|SUMMARY|what\(\)|Test unit written" "$log" | head -n 20 || true
  fi
  local seconds=$(($(date +%s) - start)) runs rate
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  printf '%-16s %-6s %12s runs %6d s %8s exec/s\n' "$t" "$status" "${runs:-?}" "$seconds" "${rate:-?}" \
    >"$build/fuzz-work/$t.summary"
  [ "$status" = ok ]
}

# Each target is one single-threaded process: FUZZ_JOBS of them (default: the
# machine's cores) run at once, so five 60 s targets take 3 minutes on two cores.
jobs=${FUZZ_JOBS:-$(nproc)}
mkdir -p "$build/fuzz-work"
failed=0
pids=()
for t in $targets; do
  echo "== fuzz_$t $*"
  rm -f "$build/fuzz-work/$t.summary"
  fuzz_one "$t" "$@" &
  pids+=($!)
  if [ "${#pids[@]}" -ge "$jobs" ]; then
    wait "${pids[0]}" || failed=1
    pids=("${pids[@]:1}")
  fi
done
for pid in "${pids[@]}"; do wait "$pid" || failed=1; done
echo "== fuzzing summary"
for t in $targets; do
  cat "$build/fuzz-work/$t.summary" 2>/dev/null || { echo "$t: no summary (did not run)"; failed=1; }
done
exit $failed
