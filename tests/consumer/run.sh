#!/usr/bin/env bash
# Installs the built tree into a temporary prefix, builds the consumer project (the README's
# example) against it and runs it on a sequence the installed `gausshand synth` writes.
set -euo pipefail
build_dir=$1
src_dir=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
# Same compiler and flags as the tree under test: the libraries of a sanitizer build need
# the sanitizer runtime linked into the executable too.
cache_value() { sed -n "s/^$1:[A-Z]*=//p" "$build_dir/CMakeCache.txt"; }
cmake -S "$src_dir" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
    "-DCMAKE_CXX_COMPILER=$(cache_value CMAKE_CXX_COMPILER)" \
    "-DCMAKE_CXX_FLAGS=$(cache_value CMAKE_CXX_FLAGS)" \
    "-DCMAKE_EXE_LINKER_FLAGS=$(cache_value CMAKE_EXE_LINKER_FLAGS)" >/dev/null
cmake --build "$work/build" >/dev/null
# A short synthetic sequence written by the installed program; the consumer tracks it.
"$work/prefix/bin/gausshand" synth --out "$work/seq" --motion fingerwave --frames 20 --noise kinect1 \
    --seed 3 --quiet
"$work/build/consumer" "$work/seq"
