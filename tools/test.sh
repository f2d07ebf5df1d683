#!/usr/bin/env bash
# Installs what is missing, builds (warnings as errors) and runs every test.
#   tools/test.sh              Release build in build/ and the whole ctest suite
#   tools/test.sh --sanitize   the suite again under AddressSanitizer + UBSan (gcc) in
#                              build-asan/, but for the few slow fits listed in
#                              tests/reliability/sanitizer/release_only.txt; any report
#                              (memory error, leak, undefined behaviour) aborts the test and
#                              fails the run
# Environment: TEST_JOBS (parallel build and test jobs, default nproc). build/ is configured
# exactly as tools/demo.sh configures it (tools/build_env.sh), and both compile through
# ccache when it is installed.
# The sanitizer build uses -O1 -g1 (line tables for symbolized reports, half the compile
# time of -O2 -g) for tests and tools and -O2 for the library modules, where the tests
# spend their time under the sanitizers; no benchmarks. Figures: docs/reliability.md.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
source tools/build_env.sh

JOBS="${TEST_JOBS:-$(nproc)}"
BUILD=build
EXTRA=()
CTEST_ARGS=()
if [ "${1:-}" = "--sanitize" ]; then
  BUILD=build-asan
  SAN="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
  EXTRA=(-DGAUSSHAND_WERROR=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
         "-DCMAKE_CXX_FLAGS=$SAN"
         "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
         "-DGAUSSHAND_MODULE_CXX_FLAGS=-O2"
         "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined"
         "-DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=address,undefined"
         -DGAUSSHAND_BUILD_BENCHMARKS=OFF)
  supp="$PWD/tests/reliability/sanitizer"
  # The few known-answer fits that take over 30 s under the sanitizers run in the release
  # stage only (the list says why, with their times).
  skip=$(grep -v '^#' "$supp/release_only.txt" | sed '/^$/d; s/\./\\./g' | paste -sd'|')
  [ -n "$skip" ] && CTEST_ARGS=(-E "^($skip)\$")
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:check_initialization_order=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$supp/ubsan.supp"
  export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
else
  EXTRA=("${GAUSSHAND_RELEASE_FLAGS[@]}")
fi

start=$SECONDS
ccache_zero
cmake -S . -B "$BUILD" "${EXTRA[@]}" "${GAUSSHAND_LAUNCHER[@]}" >/dev/null
cmake --build "$BUILD" -j"$JOBS"
built=$SECONDS
ccache_summary "test: $BUILD"
ctest --test-dir "$BUILD" -j"$JOBS" --output-on-failure --timeout 900 "${CTEST_ARGS[@]}" | tee "$BUILD/ctest.log"
echo "test: $BUILD: build $((built - start)) s, ctest $((SECONDS - built)) s"
# The five slowest tests (awk reads all its input: no SIGPIPE under pipefail).
echo "test: slowest tests:"
sed -nE 's/.*Test +#[0-9]+: ([^ ]+) .* ([0-9.]+) sec$/\2 \1/p' "$BUILD/ctest.log" | sort -rn \
  | awk 'NR <= 5 {printf "test:   %8.1f s  %s\n", $1, $2}'
