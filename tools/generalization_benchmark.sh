#!/usr/bin/env bash
# Hands, surfaces, sensors and scenes the tracker was not built from (docs/generalization.md):
# renders the held-out sequences below, tracks each at the defaults, started by itself (no
# initial pose), and prints per sequence the mean fingertip error and the fraction of frames
# under 20 mm, then the pooled figures, recovery from injected wrong poses
# (`eval-guidance`) and static-gesture accuracy on the two `gestures` sequences, against
# the targets of issue 14. A benchmark, not a test: about five minutes.
#   tools/generalization_benchmark.sh
# The set was fixed before anything was tuned on it and no default may be chosen on it:
# - surfaces: the Leap Motion "Handsolo" mesh (../shared/data/hands/leap-handsolo, never
#   used to make the models or to train the forest) and the WebXR mesh with proportions
#   and sizes that no default was tuned on;
# - seeds 9101-9108 (no other script or test uses them);
# - both sensor noise models, clutter, both hands.
# Needs ../shared/data (the Leap mesh); exits with a message when it is absent.
# Output in ${GAUSSHAND_BENCH_OUT:-out/generalization}.
set -euo pipefail
cd "$(dirname "$0")/.."
LEAP=${GAUSSHAND_SHARED_DATA_DIR:-../shared/data}/hands/leap-handsolo/right.glb
if [ ! -f "$LEAP" ]; then
  echo "generalization_benchmark: the Leap hand mesh $LEAP is missing (needs ../shared/data)" >&2
  exit 1
fi
source tools/build_env.sh
prepare_cli
OUT=${GAUSSHAND_BENCH_OUT:-out/generalization}
WEBXR=models/webxr-generic-hand/right.glb
mkdir -p "$OUT"
# name  mesh  hand  scale  finger factors  motion  frames  noise  clutter  seed
SEQS=(
  "leap_k1_wall      $LEAP  right 1.00 1,1,1,1,1              random      300 kinect1 wall  9101"
  "leap_s085_tof     $LEAP  right 0.85 1,1,1,1,1              random      300 tof     table 9102"
  "leap_left_s110    $LEAP  left  1.10 1,1,1,1,1              random      300 kinect1 none  9103"
  "webxr_prop_s092   $WEBXR right 0.92 1.1,0.9,1.05,1.1,0.95  random      300 kinect1 all   9104"
  "webxr_left_s115   $WEBXR left  1.15 0.95,1.05,1,0.95,1.05  random      300 tof     wall  9105"
  "leap_count_s105   $LEAP  right 1.05 1,1,1,1,1              fingercount 300 kinect1 wall  9108"
  "leap_gestures     $LEAP  right 0.95 1,1,1,1,1              gestures    800 kinect1 wall  9106"
  "webxr_gestures    $WEBXR right 1.10 1,0.95,1.05,1.05,1     gestures    800 tof     none  9107"
)
printf '%-18s %-6s %-5s %-22s %-11s %-8s %-6s %10s %8s\n' sequence mesh hand "scale, fingers" motion noise clutter "tip (mm)" "<20 mm"
REPORTS=() GGT=() GPRED=()
for s in "${SEQS[@]}"; do
  read -r name mesh hand scale fingers motion frames noise clutter seed <<<"$s"
  seq="$OUT/seq_$name"
  [ -f "$seq/sequence.json" ] || $GH synth --out "$seq" --mesh "$mesh" --hand "$hand" --hand-scale "$scale" \
      --finger-scale "$fingers" --motion "$motion" --frames "$frames" --noise "$noise" --clutter "$clutter" \
      --seed "$seed" --quiet
  $GH track "$seq" --out "$OUT/track_$name" --quiet
  $GH eval --gt "$seq" --pred "$OUT/track_$name/poses.jsonl" --out "$OUT/track_$name/report.json" > "$OUT/track_$name/eval.txt"
  tip=$(awk '/^fingertip error/ && !d {print $4; d = 1}' "$OUT/track_$name/eval.txt")
  u20=$(awk '$1 == "<=" && $2 == 20 {print $4; exit}' "$OUT/track_$name/eval.txt")
  meshname=$([ "$mesh" = "$LEAP" ] && echo leap || echo webxr)
  printf '%-18s %-6s %-5s %-22s %-11s %-8s %-6s %10s %7s%%\n' "$name" "$meshname" "$hand" "$scale $fingers" \
      "$motion" "$noise" "$clutter" "$tip" "$u20"
  REPORTS+=("$OUT/track_$name/report.json")
  if [ "$motion" = gestures ]; then GGT+=("$seq") GPRED+=("$OUT/track_$name/poses.jsonl"); fi
done
# Pooled over every frame of every sequence (from the eval reports): mean fingertip error
# over the frames with a pose, and frames under 20 mm among all frames with a hand.
python3 - "${REPORTS[@]}" <<'PY'
import json, sys
reports = [json.load(open(p)) for p in sys.argv[1:]]
evaluated = sum(r["evaluated_frames"] for r in reports)
frames = sum(r["frames"] for r in reports)
mean = sum((r["mean_fingertip_error_mm"] or 0.0) * r["evaluated_frames"] for r in reports) / max(1, evaluated)
under = sum(r["fraction_below_mm"]["20"] * r["frames"] for r in reports) / max(1, frames)
print("pooled: %d frames, mean fingertip error %.2f mm, %.1f %% of frames under 20 mm" % (frames, mean, 100 * under))
PY
echo "== recovery from wrong poses (eval-guidance, 50 trials, random sequences)"
RANDOM_SEQS=()
for s in "${SEQS[@]}"; do
  read -r name _ _ _ _ motion _ <<<"$s"
  [ "$motion" = random ] && RANDOM_SEQS+=("$OUT/seq_$name")
done
$GH eval-guidance "${RANDOM_SEQS[@]}" --modes guided --frames 120 --report "$OUT/guidance.json" |
    grep -E "recovered|with guidance"
echo "== static gestures, tracked (both gestures sequences summed)"
$GH gesture-eval --gt "${GGT[@]}" --pred "${GPRED[@]}" --out "$OUT/gestures_tracked.md" --quiet
grep '\*\*average' "$OUT/gestures_tracked.md"
echo "== static gestures, ground-truth poses (what the rules can do on these hands)"
$GH gesture-eval --gt "${GGT[@]}" --out "$OUT/gestures_gt.md" --quiet
grep '\*\*average' "$OUT/gestures_gt.md"
echo "targets: mean <= 10 mm, >= 90 % of frames under 20 mm, recovery >= 90 %, gestures >= 95 %"
