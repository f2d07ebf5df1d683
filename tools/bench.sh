#!/usr/bin/env bash
# Builds Release and runs the benchmark programs (never part of the test suite).
#   tools/bench.sh                 all benchmarks
#   tools/bench.sh bench_tracker   only the named ones
# bench_soak runs 100,000 frames and takes several minutes; it is left out unless named.
# bench_scaling and bench_stages also write JSON to build/bench/, from which
# tools/plot_scaling.py draws build/bench/scaling.svg (docs/performance.md, "Scaling").
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
source tools/build_env.sh
configure_release
ALL=(bench_synth bench_io bench_forest bench_tracker bench_stages bench_scaling bench_solver_vs_ceres bench_color bench_classic bench_two_hands)
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=("${ALL[@]}")
cmake --build build -j"$(nproc)" --target "${TARGETS[@]}"
mkdir -p build/bench
for b in "${TARGETS[@]}"; do
  echo "== $b"
  case "$b" in
    bench_stages|bench_scaling)
      build/tests/benchmarks/"$b" --benchmark_out=build/bench/"$b".json --benchmark_out_format=json ;;
    *) build/tests/benchmarks/"$b" ;;
  esac
done
if [ -f build/bench/bench_scaling.json ] && [ -f build/bench/bench_stages.json ]; then
  python3 tools/plot_scaling.py build/bench/bench_scaling.json build/bench/bench_stages.json \
      > build/bench/scaling.svg && echo "bench: wrote build/bench/scaling.svg"
fi
