#!/usr/bin/env bash
# The seven Dexter-like motions (docs/tracking.md, "Accuracy and speed"): renders each from
# the WebXR mesh (300 frames, kinect1 noise, seed 1), tracks it from the ground-truth first
# pose with the guidance off (the tracker alone) and prints each motion's mean fingertip
# error, the fraction of frames under 20 mm and the median wall and CPU time per frame, and
# their means. A benchmark, not a test: about two minutes on two idle cores.
#   tools/motion_benchmark.sh                      SoG, the shipped models/hand_sog.json
#   tools/motion_benchmark.sh --model models/hand_sag.json [other gausshand track options]
# Output in ${GAUSSHAND_BENCH_OUT:-out/motions}.
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/build_env.sh
prepare_cli
OUT=${GAUSSHAND_BENCH_OUT:-out/motions}
mkdir -p "$OUT"
printf '%-12s %9s %9s %9s %9s\n' motion "tip (mm)" "<20 mm" "wall ms" "CPU ms"
for m in adbadd fingercount fingerwave flexex1 pinch random tigergrasp; do
  seq="$OUT/seq_$m"
  [ -f "$seq/sequence.json" ] || $GH synth --out "$seq" --motion "$m" --frames 300 --noise kinect1 --seed 1 --quiet
  $GH track "$seq" --out "$OUT/track_$m" --init-pose-from-gt --guidance off --quiet "$@"
  $GH eval --gt "$seq" --pred "$OUT/track_$m/poses.jsonl" --out "$OUT/track_$m/report.json" --quiet
  python3 - "$OUT/track_$m" "$m" <<'PY'
import json, statistics, sys
d, m = sys.argv[1], sys.argv[2]
r = json.load(open(d + "/report.json"))
s = json.load(open(d + "/summary.json"))
cpu = [json.loads(l)["timing_ms"]["cpu"] for l in open(d + "/poses.jsonl") if l.strip()]
print("%-12s %9.2f %8.1f%% %9.2f %9.2f" % (m, r["mean_fingertip_error_mm"], 100 * r["fraction_below_mm"]["20"],
      s["median_ms_per_frame"], statistics.median(cpu)))
PY
done | tee "$OUT/table.txt"
awk '{t += $2; f += $3; w += $4; c += $5; n++} END {printf "%-12s %9.2f %8.1f%% %9.2f %9.2f\n", "mean", t / n, f / n, w / n, c / n}' "$OUT/table.txt"
