#!/usr/bin/env bash
# The main job on the shipped defaults: installs what is missing, builds Release, renders a
# short synthetic sequence from the WebXR hand mesh, tracks it with the default model
# (starting by itself), evaluates against the ground truth and prints accuracy and speed.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
source tools/build_env.sh
# build/ is configured exactly as tools/test.sh configures it: the tests reuse this build.
configure_release
cmake --build build -j"$(nproc)" --target gausshand_cli
GH=build/tools/gausshand
OUT=${GAUSSHAND_DEMO_OUT:-out/demo}
mkdir -p "$OUT"

echo "== default hand model"
$GH info models/hand_sog.json --picture "$OUT/model.png" | head -n 12
echo "   picture: $OUT/model.png"

echo "== tracking: synthesize, track, evaluate (docs/tracking.md)"
# The tracker starts by itself, guided by the hand-part forest and fingertip detections.
$GH synth --out "$OUT/seq_fingerwave" --motion fingerwave --frames 120 --noise kinect1 --seed 1 --quiet
$GH track "$OUT/seq_fingerwave" --out "$OUT/track_fingerwave" --overlay
$GH eval --gt "$OUT/seq_fingerwave" --pred "$OUT/track_fingerwave/poses.jsonl" \
    --out "$OUT/track_fingerwave/report.json" | sed -n 3,9p
echo "   speed: $(tr -d '\n ' < "$OUT/track_fingerwave/summary.json")"
echo "   overlays: $OUT/track_fingerwave/overlay/"
