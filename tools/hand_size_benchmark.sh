#!/usr/bin/env bash
# Hands of other sizes and proportions, started by itself (docs/tracking.md, "Hand size"):
# for each hand, renders a 300-frame sequence from the WebXR mesh scaled to it, then tracks
# it three ways at the defaults (guided, started by itself): with the online scale (the
# default), with the model's size pinned (--online-scale off), and with the true model
# (the default model with the hand's proportions, pinned). Prints the mean fingertip error
# of each, the online estimate after 60 frames and at the end, and the ratio of the online
# error to the true model's (target <= 1.15). A benchmark, not a test: a few minutes.
#   tools/hand_size_benchmark.sh            the held-out hands below
# The hands, seed and motion were fixed before any default was chosen; the defaults were
# tuned on seeds 101 and 102 only. Output in ${GAUSSHAND_BENCH_OUT:-out/hand_size}.
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/build_env.sh
prepare_cli
OUT=${GAUSSHAND_BENCH_OUT:-out/hand_size}
SEED=${HAND_SIZE_SEED:-301}
MOTION=${HAND_SIZE_MOTION:-random}
mkdir -p "$OUT"
# name  scale  finger factors (thumb,index,middle,ring,little)
HANDS=(
  "default 1 1,1,1,1,1"
  "s0.8 0.8 1,1,1,1,1"
  "s0.9 0.9 1,1,1,1,1"
  "s1.1 1.1 1,1,1,1,1"
  "s1.2 1.2 1,1,1,1,1"
  "propA 1 1,1.15,1.1,0.9,0.85"
  "propB 1 0.9,0.9,1.05,1.1,1.15"
)
tip() { $GH eval --gt "$1" --pred "$2/poses.jsonl" --out "$2/report.json" | awk '/^fingertip error/ && !done {print $4; done = 1}'; }
printf '%-8s %-7s %-21s %9s %9s %9s %7s %8s %8s\n' hand scale fingers "online" "pinned" "true" ratio "scale@60" "scale@300"
for h in "${HANDS[@]}"; do
  read -r name scale fingers <<<"$h"
  seq="$OUT/seq_$name"
  [ -f "$seq/sequence.json" ] || $GH synth --out "$seq" --motion "$MOTION" --frames 300 --seed "$SEED" \
      --noise kinect1 --clutter wall --hand-scale "$scale" --finger-scale "$fingers" --quiet
  $GH fit-model "$seq" --proportions "$scale,$fingers" --out "$OUT/true_$name.json" --quiet
  s60=$($GH track "$seq" --out "$OUT/online60_$name" --frames 60 | awk '/^hand scale/ {print $3}')
  s300=$($GH track "$seq" --out "$OUT/online_$name" | awk '/^hand scale/ {print $3}')
  $GH track "$seq" --out "$OUT/pinned_$name" --online-scale off --quiet
  $GH track "$seq" --out "$OUT/true_$name" --online-scale off --model "$OUT/true_$name.json" --quiet
  e_on=$(tip "$seq" "$OUT/online_$name")
  e_pin=$(tip "$seq" "$OUT/pinned_$name")
  e_true=$(tip "$seq" "$OUT/true_$name")
  printf '%-8s %-7s %-21s %6s mm %6s mm %6s mm %7.2f %8s %8s\n' "$name" "$scale" "$fingers" "$e_on" "$e_pin" \
      "$e_true" "$(awk -v a="$e_on" -v b="$e_true" 'BEGIN {print a / b}')" "$s60" "$s300"
done
