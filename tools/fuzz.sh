#!/usr/bin/env bash
# Builds the libFuzzer harnesses (tests/fuzz/) with clang in build-fuzz/ and runs them,
# failing on any crash, leak, sanitizer report or contract violation. Two modes:
#
#   tools/fuzz.sh [HARNESS...]            deterministic (what CI runs): each harness first
#                                         replays its whole seed corpus, then executes a
#                                         fixed number of mutated inputs (RUNS below) from
#                                         the fixed seed FUZZ_SEED=1, in a fresh work corpus.
#                                         Address-space randomization is off, so the same
#                                         commit gives the same inputs, the same
#                                         coverage and the same verdict under any load.
#   tools/fuzz.sh --runs N [HARNESS...]   the same with N inputs per harness
#   tools/fuzz.sh --time S [HARNESS...]   open-ended campaign by hand: S seconds per harness,
#                                         the work corpus kept between runs (build-fuzz/corpus/)
#                                         and, with FUZZ_SEED=0, a fresh random seed each run
#
# Environment: FUZZ_JOBS (harnesses run at once, default nproc), FUZZ_RSS_MB (memory limit
# per harness, default 2048), FUZZ_SEED (default 1). Inputs that crash are kept in
# build-fuzz/findings/<harness>/; the seeds in tests/fuzz/corpus/ are read, never modified.
# docs/reliability.md has the figures and how to keep a finding as a regression test.
set -euo pipefail
cd "$(dirname "$0")/.."

MODE=runs
RUNS_OVERRIDE=""
SECONDS_EACH=""
case "${1:-}" in
  --runs) MODE=runs; RUNS_OVERRIDE="${2:?--runs needs a number}"; shift 2 ;;
  --time) MODE=time; SECONDS_EACH="${2:?--time needs seconds}"; shift 2 ;;
  -*) echo "fuzz: unknown option $1 (use --runs N or --time S)" >&2; exit 2 ;;
esac
BUILD=build-fuzz
JOBS="${FUZZ_JOBS:-$(nproc)}"
RSS_MB="${FUZZ_RSS_MB:-2048}"
SEED="${FUZZ_SEED:-1}"

# Inputs per harness in the deterministic mode: about what each harness executed in 30 s
# on the idle 2-core CI machine (two harnesses at a time), so the stage takes about as
# long as the time-based stage it replaces (docs/reliability.md).
declare -A RUNS=(
  [fuzz_hand_model]=180000 [fuzz_sequence]=100000 [fuzz_png]=80000
  [fuzz_groundtruth]=90000 [fuzz_poses]=60000 [fuzz_hand_mesh]=35000
  [fuzz_gltf_animation]=70000 [fuzz_forest]=1400000 [fuzz_gesture_rules]=400000
  [fuzz_dollar_templates]=600000 [fuzz_dynamic_models]=500000 [fuzz_bridge_mapping]=150000
  [fuzz_skin_model]=2000  # each valid model rebuilds its 262 144-entry table: ~30 inputs/s
)
ALL=(fuzz_hand_model fuzz_sequence fuzz_png fuzz_groundtruth fuzz_poses fuzz_hand_mesh
     fuzz_gltf_animation fuzz_forest fuzz_gesture_rules fuzz_dollar_templates
     fuzz_dynamic_models fuzz_bridge_mapping fuzz_skin_model)
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=("${ALL[@]}")
for t in "${TARGETS[@]}"; do
  [ -n "${RUNS[$t]:-}" ] || { echo "fuzz: no harness named $t (have: ${ALL[*]})" >&2; exit 2; }
done

command -v clang++ >/dev/null || { echo "fuzz: clang++ not found (tools/setup.sh installs it)" >&2; exit 1; }
source tools/build_env.sh

SAN="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
CXX=clang++ CC=clang cmake -S . -B "$BUILD" -DGAUSSHAND_FUZZERS=ON -DBUILD_SHARED_LIBS=OFF \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo "${GAUSSHAND_LAUNCHER[@]}" \
    -DGAUSSHAND_BUILD_BENCHMARKS=OFF "-DCMAKE_CXX_FLAGS=$SAN" \
    "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined" >/dev/null

build_start=$SECONDS
ccache_zero
cmake --build "$BUILD" -j"$(nproc)" --target "${TARGETS[@]}"
ccache_summary "fuzz: build $((SECONDS - build_start)) s"

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=1
# Deterministic mode runs the harnesses with address-space randomization off: libFuzzer
# learns from the operands of comparisons, and comparisons of pointers would otherwise feed
# it different values on every run (measured: the same seed and inputs reached 1359 and 1368
# edges in two runs with it on, 1375 in both with it off).
NORAND=()
if [ "$MODE" = runs ]; then
  if setarch "$(uname -m)" -R true 2>/dev/null; then
    NORAND=(setarch "$(uname -m)" -R)
  else
    echo "fuzz: warning: setarch -R is not permitted here; runs may differ between machines" >&2
  fi
fi
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

run_one() {
  local name="$1" seeds="tests/fuzz/corpus/${1#fuzz_}"
  local work findings="$BUILD/findings/$name" limit=()
  local log="$BUILD/findings/$name.log"
  if [ "$MODE" = runs ]; then
    # A fresh work corpus: what earlier runs found must not change this run's inputs. No
    # periodic corpus reload (it is timed), and a per-input timeout far above any input's
    # time, so that only a real hang, never the machine's load, can fail the run.
    work="$BUILD/ci-corpus/$name"
    rm -rf "$work"
    limit=(-runs="${RUNS_OVERRIDE:-${RUNS[$name]}}" -reload=0 -timeout=120)
  else
    work="$BUILD/corpus/$name"
    limit=(-max_total_time="$SECONDS_EACH" -timeout=10)
  fi
  mkdir -p "$work" "$findings"
  local dict=()
  # The JSON-based formats get a dictionary of JSON syntax and field names; PNG and the
  # binary forest format do without.
  case "$name" in
    fuzz_png|fuzz_forest) ;;
    *) dict=(-dict=tests/fuzz/json.dict) ;;
  esac
  local start=$SECONDS
  mkdir -p "$BUILD/scratch/$name"
  if GAUSSHAND_FUZZ_SCRATCH="$BUILD/scratch/$name" "${NORAND[@]}" "$BUILD/tests/fuzz/$name" "${limit[@]}" -rss_limit_mb="$RSS_MB" -seed="$SEED" \
       -print_final_stats=1 -artifact_prefix="$findings/" "${dict[@]}" \
       "$work" "$seeds" >"$log" 2>&1; then
    local execs cov
    execs=$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}')
    cov=$(grep -E '^#[0-9]+' "$log" | tail -1 | grep -oE 'cov: [0-9]+' | awk '{print $2}')
    echo "fuzz: $name ok ($((SECONDS - start)) s, ${execs:-?} runs, coverage ${cov:-?} edges," \
         "corpus $(ls "$work" | wc -l) inputs)"
  else
    echo "fuzz: $name FAILED; log $log, inputs in $findings/:" >&2
    grep -E 'ERROR|fuzz contract|SUMMARY|Test unit written' "$log" | head -8 >&2
    return 1
  fi
}

status=0
pids=()
for t in "${TARGETS[@]}"; do
  run_one "$t" &
  pids+=($!)
  if [ ${#pids[@]} -ge "$JOBS" ]; then
    wait "${pids[0]}" || status=1
    pids=("${pids[@]:1}")
  fi
done
for p in "${pids[@]}"; do wait "$p" || status=1; done
if [ $status -eq 0 ]; then
  if [ "$MODE" = runs ]; then
    echo "fuzz: all ${#TARGETS[@]} harnesses ran their fixed inputs (seed $SEED) without a finding"
  else
    echo "fuzz: all ${#TARGETS[@]} harnesses ran ${SECONDS_EACH} s without a finding"
  fi
fi
exit $status
