#!/usr/bin/env bash
# Two hands at once (docs/two_hands.md, "Measured"): for each seed, renders the two-hand
# choreography (side by side, touching, crossing, occluding, clapping; 270 frames = one
# cycle, kinect1 noise) three times - both hands, the right hand alone and the left hand
# alone, each moving exactly as in the pair - tracks the pair with `track --hands 2` and
# each hand alone with the one-hand tracker, all started by themselves, and prints per hand
# the mean fingertip error in the pair and alone (target: within 20 %), identity swaps per
# 1000 frames (target <= 1), left/right right on the matched frames (target >= 98 %) and
# the CPU time per frame of the pair and of one hand alone (target <= 2x).
# A benchmark, not a test: a few minutes.
#   tools/two_hands_benchmark.sh [SEED ...]     default: the held-out seeds 611 612 613
# The seeds were fixed before anything was tuned; tuning used seeds 601-604 only. A second
# held-out set, 621 622 623, was first run after the session-16 changes were decided
# (docs/two_hands.md, "Measured").
# Output in ${GAUSSHAND_BENCH_OUT:-out/two_hands}.
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/build_env.sh
prepare_cli
OUT=${GAUSSHAND_BENCH_OUT:-out/two_hands}
SEEDS=("$@")
[ ${#SEEDS[@]} -gt 0 ] || SEEDS=(611 612 613)
FRAMES=${TWO_HANDS_FRAMES:-270}
mkdir -p "$OUT"
tip() { $GH eval --gt "$1" --pred "$2/poses.jsonl" | awk '/^fingertip error/ && !done {print $4; done = 1}'; }
cpu() { python3 -c "import json,statistics,sys; print('%.2f' % statistics.median(json.loads(l)['timing_ms']['cpu'] for l in open(sys.argv[1])))" "$1/poses.jsonl"; }
printf '%-5s %-6s %9s %9s %7s %7s %9s %11s %11s\n' seed hand "pair_mm" "alone_mm" ratio swaps "lr_ok" "pair_cpu" "alone_cpu"
for seed in "${SEEDS[@]}"; do
  for draw in both right left; do
    seq="$OUT/seq_${seed}_$draw"
    [ -f "$seq/sequence.json" ] || $GH synth --out "$seq" --motion random --frames "$FRAMES" --seed "$seed" \
        --noise kinect1 --hands 2 --draw-hands "$draw" --quiet
  done
  $GH track "$OUT/seq_${seed}_both" --out "$OUT/pair_$seed" --hands 2 --quiet
  $GH eval --gt "$OUT/seq_${seed}_both" --pred "$OUT/pair_$seed/poses.jsonl" --hands-out "$OUT/pair_$seed/hands.json" --quiet
  pair_cpu=$(cpu "$OUT/pair_$seed")
  for hand in right left; do
    $GH track "$OUT/seq_${seed}_$hand" --out "$OUT/alone_${seed}_$hand" --quiet
    alone=$(tip "$OUT/seq_${seed}_$hand" "$OUT/alone_${seed}_$hand")
    alone_cpu=$(cpu "$OUT/alone_${seed}_$hand")
    read -r pair swaps lr <<<"$(python3 -c "
import json, sys
r = json.load(open(sys.argv[1]))
h = [x for x in r['hands'] if x['handedness'] == sys.argv[2]][0]
e = h['mean_fingertip_error_mm']
print('%.2f %d %.1f' % (e if e is not None else float('nan'), h['identity_swaps'], 100 * (h['handedness_accuracy'] or 0)))
" "$OUT/pair_$seed/hands.json" "$hand")"
    printf '%-5s %-6s %6s mm %6s mm %7.2f %7s %8s %% %8s ms %8s ms\n' "$seed" "$hand" "$pair" "$alone" \
        "$(awk -v a="$pair" -v b="$alone" 'BEGIN {print a / b}')" "$swaps" "$lr" "$pair_cpu" "$alone_cpu"
  done
done
