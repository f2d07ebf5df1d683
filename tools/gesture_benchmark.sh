#!/usr/bin/env bash
# End-to-end gesture accuracy on tracked poses (docs/gestures.md, section 6): renders the
# synthetic `gestures` motion for several seeds (800 frames, 1-2 s holds, one instance of
# each of the 13 static gestures per seed), tracks each with the default settings, and
# prints one table per gesture with the counts of all seeds summed, for N = 24, 42 and 100,
# plus the ground-truth table of the same sequences. A benchmark, not a test: about 20 s of
# CPU per seed.
#   tools/gesture_benchmark.sh                 seeds 1..20
#   tools/gesture_benchmark.sh 5 6 7           the named seeds
#   GAUSSHAND_TRACK_FLAGS="--detection-reset always" tools/gesture_benchmark.sh   other track flags
# Output (and the sequences) in ${GAUSSHAND_BENCH_OUT:-out/gesture_benchmark}.
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/build_env.sh
prepare_cli
OUT=${GAUSSHAND_BENCH_OUT:-out/gesture_benchmark}
SEEDS=("$@")
[ ${#SEEDS[@]} -eq 0 ] && SEEDS=($(seq 1 20))
read -r -a FLAGS <<< "${GAUSSHAND_TRACK_FLAGS:-}"
mkdir -p "$OUT"
GT=() PRED=()
for s in "${SEEDS[@]}"; do
  seq_dir="$OUT/seq_$s"
  [ -f "$seq_dir/groundtruth.jsonl" ] ||
    $GH synth --out "$seq_dir" --motion gestures --frames 800 --seed "$s" --quiet
  $GH track "$seq_dir" --out "$OUT/track_$s" --quiet "${FLAGS[@]}"
  $GH eval --gt "$seq_dir" --pred "$OUT/track_$s/poses.jsonl" --out "$OUT/track_$s/report.json" --quiet
  GT+=("$seq_dir") PRED+=("$OUT/track_$s/poses.jsonl")
  echo "seed $s: mean fingertip error $(sed -n 's/.*"mean_fingertip_error_mm": *\([0-9.]*\).*/\1/p' \
      "$OUT/track_$s/report.json" | head -n 1) mm"
done
echo "== tracked poses, ${#SEEDS[@]} seeds summed"
$GH gesture-eval --gt "${GT[@]}" --pred "${PRED[@]}" --out "$OUT/tracked.md"
echo "== ground-truth poses, the same seeds"
$GH gesture-eval --gt "${GT[@]}" --out "$OUT/ground_truth.md" --quiet
grep '\*\*average' "$OUT/ground_truth.md"
