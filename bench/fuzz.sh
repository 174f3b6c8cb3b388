#!/usr/bin/env bash
# Bench job: every libFuzzer target for 10 million executions (RUNS=N to
# change), from the seed corpus; prints executions and executions per second
# per target and fails on any crash. Builds the targets in build-fuzz (clang)
# first; BUILD_DIR=... to use another directory. See docs/fuzzing.md.
set -euo pipefail
cd "$(dirname "$0")/.."
# One target at a time: the executions per second are a measurement.
FUZZ_JOBS=${FUZZ_JOBS:-1} exec fuzz/run-fuzzers.sh "${BUILD_DIR:-build-fuzz}" -runs="${RUNS:-10000000}" "$@"
