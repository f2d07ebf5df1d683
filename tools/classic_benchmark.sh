#!/usr/bin/env bash
# The classical contour mode beside the model-based tracker on the same synthetic one-hand
# sequences (docs/two_hands.md, "Classical mode"): the seven Dexter-like motions (200 frames,
# kinect1 noise) and the `gestures` motion (800 frames, gesture labels), each tracked with
# `gausshand track --method model` (the defaults: detection-guided, starting by itself) and
# `--method classic`, scored by `gausshand eval`. Prints one table: time per frame (mean of
# summary.json's wall times), fingertip precision and recall at 20 mm and the error of the
# matched tips (report.json "fingertip_detection", counts summed over the seeds), and the
# gesture accuracy: per label of the classical gestures (open, fist, point, count_0..count_5)
# the share of its labelled frames with that gesture active, averaged over the labels.
# A benchmark, not a test: about 1 min of CPU per seed.
#   tools/classic_benchmark.sh                 seeds 511..515 (the report seeds; 501-503 tuned the defaults)
#   tools/classic_benchmark.sh 501 502 503     the named seeds
#   GAUSSHAND_BENCH_METHODS=classic tools/classic_benchmark.sh 501   one method
# Output (and the sequences) in ${GAUSSHAND_BENCH_OUT:-out/classic_benchmark}.
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/build_env.sh
read -r -a METHODS <<< "${GAUSSHAND_BENCH_METHODS:-model classic}"
SEEDS=("$@")
[ ${#SEEDS[@]} -eq 0 ] && SEEDS=(511 512 513 514 515)
OUT=${GAUSSHAND_BENCH_OUT:-out/classic_benchmark}
prepare_cli
MOTIONS=(adbadd fingercount fingerwave flexex1 pinch random tigergrasp gestures)
mkdir -p "$OUT"
for s in "${SEEDS[@]}"; do
  for m in "${MOTIONS[@]}"; do
    seq_dir="$OUT/seq/${m}_$s"
    if [ ! -f "$seq_dir/groundtruth.jsonl" ]; then
      if [ "$m" = gestures ]; then
        $GH synth --out "$seq_dir" --motion gestures --frames 800 --seed "$s" --quiet
      else
        $GH synth --out "$seq_dir" --motion "$m" --frames 200 --noise kinect1 --seed "$s" --quiet
      fi
    fi
    for method in "${METHODS[@]}"; do
      run="$OUT/$method/${m}_$s"
      $GH track "$seq_dir" --out "$run" --method "$method" --quiet
      $GH eval --gt "$seq_dir" --pred "$run/poses.jsonl" --out "$run/report.json" --quiet
    done
  done
  echo "seed $s done" >&2
done
python3 - "$OUT" "${#SEEDS[@]}" "${METHODS[*]}" "${MOTIONS[*]}" "${SEEDS[*]}" <<'EOF'
import json, sys
out, nseeds, methods, motions, seeds = sys.argv[1], sys.argv[2], sys.argv[3].split(), sys.argv[4].split(), sys.argv[5].split()
LABELS = ["open", "fist", "point"] + ["count_%d" % k for k in range(6)]

def load(method, motion):
    sums = dict(gt=0, det=0, match=0, err=0.0, ms=0.0, frames=0, labels={})
    for s in seeds:
        run = "%s/%s/%s_%s" % (out, method, motion, s)
        r = json.load(open(run + "/report.json"))
        t = json.load(open(run + "/summary.json"))
        d = r["fingertip_detection"]
        sums["gt"] += d["ground_truth_tips"]; sums["det"] += d["detected_tips"]; sums["match"] += d["matched_tips"]
        sums["err"] += (d["mean_matched_error_mm"] or 0.0) * d["matched_tips"]
        sums["ms"] += t["mean_ms_per_frame"] * t["frames"]; sums["frames"] += t["frames"]
        for label, c in r.get("gesture_active_by_label", {}).items():
            if label in LABELS:
                a = sums["labels"].setdefault(label, [0, 0])
                a[0] += c["correct"]; a[1] += c["frames"]
    return sums

def add(a, b):
    for k in ("gt", "det", "match", "err", "ms", "frames"): a[k] += b[k]
    for label, c in b["labels"].items():
        x = a["labels"].setdefault(label, [0, 0]); x[0] += c[0]; x[1] += c[1]

def row(name, method, s):
    p = 100.0 * s["match"] / s["det"] if s["det"] else float("nan")
    r = 100.0 * s["match"] / s["gt"] if s["gt"] else float("nan")
    e = s["err"] / s["match"] if s["match"] else float("nan")
    g = [c[0] / c[1] for c in s["labels"].values() if c[1] > 0]
    gs = "%.1f %% (%d labels)" % (100.0 * sum(g) / len(g), len(g)) if g else "-"
    print("| %s | %s | %.3f | %.1f %% | %.1f %% | %.1f | %s |" % (name, method, s["ms"] / s["frames"], p, r, e, gs))

print("seeds %s (%s), fingertips matched at 20 mm" % (" ".join(seeds), nseeds))
print("| motion | method | ms/frame | tip precision | tip recall | matched tip error (mm) | gesture accuracy |")
print("|---|---|---|---|---|---|---|")
total = {m: dict(gt=0, det=0, match=0, err=0.0, ms=0.0, frames=0, labels={}) for m in methods}
for motion in motions:
    for method in methods:
        s = load(method, motion)
        add(total[method], s)
        row(motion, method, s)
for method in methods:
    row("**all**", method, total[method])
EOF
