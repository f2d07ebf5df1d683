#!/usr/bin/env bash
# The main job on the shipped defaults: installs what is missing, builds Release, renders a
# short synthetic sequence from the WebXR hand mesh, tracks it with the default model
# (starting by itself), evaluates against the ground truth and prints accuracy and speed.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target gausshand_cli
GH=build/tools/gausshand
OUT=${GAUSSHAND_DEMO_OUT:-out/demo}
mkdir -p "$OUT"

echo "== default hand model"
$GH info models/hand_sog.json --picture "$OUT/model.png" | head -n 12
echo "   picture: $OUT/model.png"
