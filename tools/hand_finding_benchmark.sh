#!/usr/bin/env bash
# Hand finding among other objects (docs/hand_finding.md): for each seed, renders
# `--motion random --frames 60 --noise kinect1` without clutter, with a near box at the
# image border, a cup nearer than the hand, and a head and torso beside it, plus clutter-only
# (--no-hand) sequences; tracks each started by itself (no ground-truth start, guidance on)
# and prints the mean fingertip error, the tracked frames, and on no-hand sequences the
# frames a hand was reported on. A benchmark, not a test: about a minute per seed.
#   tools/hand_finding_benchmark.sh 5 11 12      seeds (default 5)
# Extra `gausshand track` options go in GAUSSHAND_TRACK_ARGS. Output in
# ${GAUSSHAND_BENCH_OUT:-out/hand_finding}.
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/build_env.sh
prepare_cli
OUT=${GAUSSHAND_BENCH_OUT:-out/hand_finding}
mkdir -p "$OUT"
SEEDS=("$@")
[ ${#SEEDS[@]} -gt 0 ] || SEEDS=(5)
SCENES=(none near-box cup head)
NOHAND=(near-box cup head near-box,cup,head,table wall,object)
printf '%-6s %-26s %10s %9s %12s\n' seed scene "tip (mm)" tracked "hand where none"
for seed in "${SEEDS[@]}"; do
  run() {  # name, synth clutter args...
    local name=$1; shift
    local seq="$OUT/s${seed}_$name"
    [ -f "$seq/sequence.json" ] || $GH synth --out "$seq" --motion random --frames 60 --seed "$seed" \
        --noise kinect1 --quiet "$@"
    # shellcheck disable=SC2086
    $GH track "$seq" --out "$seq.track" --quiet ${GAUSSHAND_TRACK_ARGS:-}
    $GH eval --gt "$seq" --pred "$seq.track/poses.jsonl" --out "$seq.track/report.json" --quiet
    python3 - "$seq.track" "$seed" "$name" <<'PY'
import json, sys
d, seed, name = sys.argv[1:4]
r = json.load(open(d + "/report.json"))
tracked = sum(any(h.get("tracked") for h in json.loads(l)["hands"]) for l in open(d + "/poses.jsonl") if l.strip())
tip = r["mean_fingertip_error_mm"]
n = r["frames"] + r["frames_without_hand"]
false = ("%d/%d" % (r["false_hand_frames"], r["frames_without_hand"])) if r["frames_without_hand"] else "-"
print("%-6s %-26s %10s %9s %12s" % (seed, name, "%.2f" % tip if tip is not None else "n/a", "%d/%d" % (tracked, n), false))
PY
  }
  for c in "${SCENES[@]}"; do run "$c" --clutter "$c"; done
  for c in "${NOHAND[@]}"; do run "nohand_$c" --clutter "$c" --no-hand; done
done | tee "$OUT/table.txt"
