#!/usr/bin/env bash
# The confidence's ROC (docs/hand_finding.md, "Confidence"). Renders a labelled set per seed
# (60 frames each): eight sequences with a hand (motions, kinect1 / ToF / no noise, a near
# box, a cup, a head, a table, hand scales 0.85 and 1.15, the Leap mesh, two of them tracked
# with the guidance off, where fits go wrong more often, one with plane removal on) and five
# without (clutter only; two with plane removal on, which leaves object pieces that hand
# finding takes for a hand, so that poses fitted to objects are among the negatives);
# tracks each started by itself (`gausshand track SEQ --out DIR`, no ground-truth start) and
# pools the frames with `gausshand eval --roc --roc-list`: AUC and TPR/FPR at the threshold
# for hand / no hand, good / bad fit (mean fingertip error < 20 mm) and good hand pose /
# rest, for the similarity confidence of before and for the confidence in poses.jsonl.
#   tools/confidence_benchmark.sh            both sets: calibration (seeds 101-110) and the
#                                            held-out set (seeds 201-206, never tuned on);
#                                            the held-out ROC goes to docs/images/confidence_roc.png
#   tools/confidence_benchmark.sh --fit      also refits the logistic model on the
#                                            calibration set and prints its coefficients and
#                                            threshold (to paste into ConfidenceOptions and
#                                            TrackerOptions::lost_confidence)
# Extra `gausshand track` options go in GAUSSHAND_TRACK_ARGS; GAUSSHAND_JOBS parallel runs
# (default 2). Output in ${GAUSSHAND_BENCH_OUT:-out/confidence}. About ten minutes on two
# idle cores.
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/build_env.sh
prepare_cli
OUT=${GAUSSHAND_BENCH_OUT:-out/confidence}
FIT=()
[ "${1:-}" = --fit ] && FIT=(--fit-confidence)
LEAP=${GAUSSHAND_SHARED_DATA_DIR:-../shared/data}/hands/leap-handsolo/right.glb
CAL_SEEDS=(101 102 103 104 105 106 107 108 109 110)
TEST_SEEDS=(201 202 203 204 205 206)
MOTIONS=(fingercount pinch tigergrasp fingerwave adbadd flexex1)
mkdir -p "$OUT"

# One line per sequence: name|synth args|track args.
scenes() {
  local s=$1
  local m1=${MOTIONS[$((s % 6))]} m2=${MOTIONS[$(((s + 2) % 6))]} m3=${MOTIONS[$(((s + 4) % 6))]}
  local scale=$([ $((s % 2)) = 1 ] && echo 0.85 || echo 1.15)
  local other=$([ $((s % 2)) = 1 ] && echo cup || echo head)
  echo "s${s}_none|--motion random --noise kinect1|--remove-planes off"
  echo "s${s}_nearbox|--motion $m1 --noise tof --clutter near-box|--remove-planes off"
  echo "s${s}_cup|--motion random --noise kinect1 --clutter cup|--remove-planes off"
  echo "s${s}_head|--motion $m2 --noise kinect1 --clutter head --hand-scale $scale|--remove-planes off"
  echo "s${s}_leap|--motion random --noise none --clutter table --mesh $LEAP|--remove-planes off"
  echo "s${s}_off|--motion $m3 --noise kinect1|--guidance off --remove-planes off"
  echo "s${s}_offcup|--motion random --noise tof --clutter cup --hand-scale 1.15|--guidance off --remove-planes off"
  echo "s${s}_nohand_all|--no-hand --noise kinect1 --clutter near-box,cup,head,table|--remove-planes off"
  echo "s${s}_nohand_wo|--no-hand --noise tof --clutter wall,object|--remove-planes off"
  echo "s${s}_nohand_$other|--no-hand --noise kinect1 --clutter $other|--remove-planes off"
  # The calibration was fitted when plane removal was off by default, so the sets above keep
  # it off; with it on, what it leaves of other objects was taken for a hand: poses fitted
  # to objects.
  echo "s${s}_planes|--motion random --noise kinect1 --clutter head,table|--remove-planes on"
  echo "s${s}_nohand_planes|--no-hand --noise kinect1 --clutter near-box,cup,head,table|--remove-planes on"
  echo "s${s}_nohand_planes_head|--no-hand --noise tof --clutter head|--remove-planes on"
}

run_one() {  # "name|synth args|track args" seed
  local name synth track
  IFS='|' read -r name synth track <<<"$1"
  local seq="$OUT/seq/$name"
  # shellcheck disable=SC2086
  [ -f "$seq/sequence.json" ] || $GH synth --out "$seq" --frames 60 --seed "$2" $synth --quiet
  # shellcheck disable=SC2086
  $GH track "$seq" --out "$OUT/track/$name" --gestures off --quiet $track ${GAUSSHAND_TRACK_ARGS:-}
}
export -f run_one
export GH OUT

for set in cal test; do
  if [ $set = cal ]; then seeds=("${CAL_SEEDS[@]}"); else seeds=("${TEST_SEEDS[@]}"); fi
  : >"$OUT/$set.list"
  for s in "${seeds[@]}"; do
    while IFS= read -r line; do
      printf '%s\t%s\n' "$line" "$s"
      echo "$OUT/seq/${line%%|*} $OUT/track/${line%%|*}/poses.jsonl" >>"$OUT/$set.list"
    done < <(scenes "$s")
  done | xargs -d '\n' -P "${GAUSSHAND_JOBS:-2}" -I{} bash -c 'IFS=$'"'"'\t'"'"' read -r l s <<<"$1"; run_one "$l" "$s"' _ {}
done

echo "== calibration set (seeds ${CAL_SEEDS[*]})"
$GH eval --roc --roc-list "$OUT/cal.list" --out "$OUT/cal_roc.json" --plot "$OUT/cal_roc.png" \
  --label "ROC of the confidence, calibration set (seeds 101-110)" "${FIT[@]}" | tee "$OUT/cal.txt"
echo "== held-out set (seeds ${TEST_SEEDS[*]})"
mkdir -p docs/images
$GH eval --roc --roc-list "$OUT/test.list" --out "$OUT/test_roc.json" --plot docs/images/confidence_roc.png \
  --label "ROC of the confidence, held-out set (seeds 201-206)" | tee "$OUT/test.txt"
