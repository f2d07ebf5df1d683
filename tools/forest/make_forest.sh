#!/usr/bin/env bash
# Reproduces models/forest.bin (docs/forest.md): renders the training and held-out
# sequences with `gausshand synth`, trains with `gausshand train-forest` and evaluates.
# Usage: tools/forest/make_forest.sh GAUSSHAND_BINARY WORK_FOLDER [OUT_FOREST]
set -euo pipefail
GH=${1:?path of the gausshand program}
WORK=${2:?folder for the generated sequences}
OUT=${3:-$(dirname "$0")/../../models/forest.bin}
BANK=${GAUSSHAND_SHARED_DATA_DIR:-$(dirname "$0")/../../../shared/data}/poses/intel-animbank
mkdir -p "$WORK"

# Training: 4 motions x both hands x 6 hand scales x 5 clutter settings x 3 noise models,
# cycled over 48 sequences of 40 frames with seeds 100..147.
motions=(poses random gestures fast)
scales=(0.82 0.9 0.97 1.0 1.1 1.2)
clutters=(none wall table object all)
noises=(none kinect1 tof)
train=()
for i in $(seq 0 47); do
  m=${motions[$((i % 4))]}
  hand=$([ $(((i / 4) % 2)) -eq 0 ] && echo right || echo left)
  seq="$WORK/train_$i"
  train+=("$seq")
  [ -f "$seq/sequence.json" ] && continue
  "$GH" synth --quiet --out "$seq" --motion "$m" --frames 40 --seed $((100 + i)) --hand "$hand" \
    --hand-scale "${scales[$((i % 6))]}" --clutter "${clutters[$((i % 5))]}" \
    --noise "${noises[$((i % 3))]}" --pose-bank "$BANK"
done

# Held out: the seven Dexter-like motions (six never used for training, `random` with new
# seeds), hand scales 0.93 and 1.06 (not used for training), both hands, seeds 900...
eval_motions=(adbadd fingercount fingerwave flexex1 pinch random tigergrasp)
heldout=()
for i in $(seq 0 13); do
  m=${eval_motions[$((i % 7))]}
  hand=$([ $((i % 2)) -eq 0 ] && echo right || echo left)
  scale=$([ $(((i / 7) % 2)) -eq 0 ] && echo 0.93 || echo 1.06)
  seq="$WORK/heldout_$i"
  heldout+=("$seq")
  [ -f "$seq/sequence.json" ] && continue
  "$GH" synth --quiet --out "$seq" --motion "$m" --frames 30 --seed $((900 + i)) --hand "$hand" \
    --hand-scale "$scale" --clutter "${clutters[$((i % 5))]}" --noise "${noises[$((i % 3))]}"
done

# Unseen surface: the Leap Motion mesh (both hands), seeds 930..937.
leap_motions=(adbadd fingercount fingerwave flexex1 pinch random tigergrasp gestures)
LEAP=${GAUSSHAND_SHARED_DATA_DIR:-$(dirname "$0")/../../../shared/data}/hands/leap-handsolo
leap=()
for i in $(seq 0 7); do
  hand=$([ $((i % 2)) -eq 0 ] && echo right || echo left)
  seq="$WORK/leap_$i"
  leap+=("$seq")
  [ -f "$seq/sequence.json" ] && continue
  "$GH" synth --quiet --out "$seq" --motion "${leap_motions[$i]}" --frames 30 --seed $((930 + i)) \
    --mesh "$LEAP/$hand.glb" --hand "$hand" --clutter "${clutters[$((i % 5))]}" --noise "${noises[$((i % 3))]}"
done

"$GH" train-forest --data "${train[@]}" --out "$OUT" --trees 3 --depth 20 --seed 1 \
  --eval "${heldout[@]}" --report "$WORK/forest_eval.json"
"$GH" train-forest --forest "$OUT" --eval "${leap[@]}" --report "$WORK/forest_eval_leap.json"
