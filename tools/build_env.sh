# Sourced by tools/demo.sh, tools/test.sh, tools/bench.sh, tools/fuzz.sh and the benchmark
# scripts (tools/*_benchmark.sh): the one
# configuration of the Release tree build/ and the compiler cache.
#
# build/ is configured the same way by all of them (Release, warnings as errors, benchmarks
# on), so running the demo and then the tests compiles each file once; the demo just builds
# fewer targets.
#
# ccache, when installed (tools/setup.sh installs it), is CMake's compiler launcher for every
# build tree. The cache lives in the user's cache directory, not in the clone, and paths are
# hashed relative to the clone, so a second fresh clone on the same machine recompiles
# almost nothing. GAUSSHAND_CCACHE=0 turns it off; CCACHE_DIR and CCACHE_MAXSIZE are
# honoured.
GAUSSHAND_RELEASE_FLAGS=(-DCMAKE_BUILD_TYPE=Release -DGAUSSHAND_WERROR=ON
                         -DGAUSSHAND_BUILD_BENCHMARKS=ON)
GAUSSHAND_LAUNCHER=()
if [ "${GAUSSHAND_CCACHE:-1}" != 0 ] && command -v ccache >/dev/null 2>&1; then
  export CCACHE_DIR="${CCACHE_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/ccache}"
  export CCACHE_BASEDIR="$PWD"
  export CCACHE_NOHASHDIR=1
  export CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-5G}"
  GAUSSHAND_LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi

# configure_release: configures build/ (quietly) the one way every script does.
configure_release() {
  cmake -S . -B build "${GAUSSHAND_RELEASE_FLAGS[@]}" "${GAUSSHAND_LAUNCHER[@]}" >/dev/null
}

# ccache_summary LABEL: one line of cache hits and misses since the last ccache_zero.
ccache_zero() { [ ${#GAUSSHAND_LAUNCHER[@]} -eq 0 ] || ccache --zero-stats >/dev/null; }
ccache_summary() {
  [ ${#GAUSSHAND_LAUNCHER[@]} -eq 0 ] && return 0
  local s
  s=$(ccache --print-stats 2>/dev/null) || return 0
  local hit miss
  hit=$(awk -F'\t' '$1=="direct_cache_hit"||$1=="preprocessed_cache_hit"{h+=$2} END{print h+0}' <<<"$s")
  miss=$(awk -F'\t' '$1=="cache_miss"{print $2+0}' <<<"$s")
  echo "$1: ccache $hit hits, ${miss:-0} misses ($CCACHE_DIR)"
}

# prepare_cli: for the benchmark scripts. Installs what is missing, configures build/ and
# builds the command-line program; sets GH to it. GAUSSHAND_CLI=PATH benchmarks that
# program instead (another build tree), building nothing.
prepare_cli() {
  if [ -n "${GAUSSHAND_CLI:-}" ]; then
    GH=$GAUSSHAND_CLI
    return 0
  fi
  tools/setup.sh >/dev/null
  configure_release
  cmake --build build -j"$(nproc)" --target gausshand_cli >/dev/null
  GH=build/tools/gausshand
}
