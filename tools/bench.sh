#!/usr/bin/env bash
# Builds Release and runs the benchmark programs (never part of the test suite).
#   tools/bench.sh                 all benchmarks
#   tools/bench.sh bench_tracker   only the named ones
# bench_soak runs 100,000 frames and takes several minutes; it is left out unless named.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
source tools/build_env.sh
configure_release
ALL=(bench_synth bench_io bench_forest bench_tracker bench_stages bench_solver_vs_ceres)
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=("${ALL[@]}")
cmake --build build -j"$(nproc)" --target "${TARGETS[@]}"
for b in "${TARGETS[@]}"; do
  echo "== $b"
  build/tests/benchmarks/"$b"
done
