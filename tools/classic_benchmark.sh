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
# Two hands (docs/two_hands.md, "Classical mode", "Two hands"):
#   tools/classic_benchmark.sh --two-hands [SEEDS]   seeds 611..613 (held out; 601-604 tuned)
# renders `synth --hands 2 --motion random --noise kinect1` (270 frames, one cycle of the
# choreography, as tools/two_hands_benchmark.sh), tracks it with `track --method classic
# --hands 2` and prints per ground-truth hand: fingertip precision and recall at 20 mm, the
# matched tips' and the palm's error, identity swaps and the share of its matched frames
# labelled right, and the time per frame (summary.json). Each ground-truth hand is matched
# per frame to a tracked hand by the least total palm distance within 10 cm (as `gausshand
# eval` matches hands without a skeleton, by their palm); swaps count the changes of the id
# matched to it; recall counts five tips per ground-truth hand and frame.
# Output (and the sequences) in ${GAUSSHAND_BENCH_OUT:-out/classic_benchmark}.
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/build_env.sh
read -r -a METHODS <<< "${GAUSSHAND_BENCH_METHODS:-model classic}"
TWO_HANDS=0
if [ "${1:-}" = --two-hands ]; then TWO_HANDS=1; shift; fi
SEEDS=("$@")
OUT=${GAUSSHAND_BENCH_OUT:-out/classic_benchmark}
prepare_cli
if [ "$TWO_HANDS" = 1 ]; then
  [ ${#SEEDS[@]} -eq 0 ] && SEEDS=(611 612 613)
  mkdir -p "$OUT"
  for s in "${SEEDS[@]}"; do
    seq_dir="$OUT/seq/two_hands_$s"
    [ -f "$seq_dir/groundtruth.jsonl" ] || $GH synth --out "$seq_dir" --hands 2 --motion random --frames 270 \
        --noise kinect1 --seed "$s" --quiet
    $GH track "$seq_dir" --out "$OUT/classic/two_hands_$s" --method classic --hands 2 --quiet
  done
  python3 - "$OUT" "${SEEDS[@]}" <<'EOF'
import itertools, json, math, sys
out, seeds = sys.argv[1], sys.argv[2:]
TIPS = [5, 10, 15, 20, 25]  # OpenXR thumb..little tips; joint 0 is the palm
GATE, TIP = 0.10, 0.020
KEYS = ("frames", "matched", "det", "tips", "err", "palm", "swaps", "lr")

def dist(a, b): return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))

def score(seed):
    gt = [json.loads(l) for l in open("%s/seq/two_hands_%s/groundtruth.jsonl" % (out, seed))]
    run = "%s/classic/two_hands_%s" % (out, seed)
    pred = {r["frame"]: r for r in map(json.loads, open(run + "/poses.jsonl"))}
    hands = []
    for g in gt:
        p = [h for h in pred.get(g["frame"], {}).get("hands", []) if h.get("tracked", True)]
        best, cost = [-1] * len(g["hands"]), None
        for perm in itertools.permutations(range(max(len(p), len(g["hands"]))), len(g["hands"])):
            a = [pi if pi < len(p) and dist(gh["joints"][0], p[pi]["palm"]) < GATE else -1
                 for gh, pi in zip(g["hands"], perm)]
            c = sum(dist(gh["joints"][0], p[pi]["palm"]) if pi >= 0 else GATE for gh, pi in zip(g["hands"], a))
            if cost is None or c < cost: best, cost = a, c
        while len(hands) < len(g["hands"]):
            hands.append(dict({k: 0 for k in KEYS}, last=None))
        for gh, pi, s in zip(g["hands"], best, hands):
            s["hand"] = gh["handedness"]; s["frames"] += 1
            if pi < 0: continue
            ph = p[pi]; s["matched"] += 1; s["palm"] += dist(gh["joints"][0], ph["palm"])
            if s["last"] is not None and ph["id"] != s["last"]: s["swaps"] += 1
            s["last"] = ph["id"]; s["lr"] += ph["handedness"] == gh["handedness"]
            tips = ph.get("fingertips", []); s["det"] += len(tips)
            used_g, used_p = set(), set()  # greedily, the closest pair first, each tip once
            for d, a, b in sorted((dist(gh["joints"][j], t), a, b) for a, j in enumerate(TIPS) for b, t in enumerate(tips)):
                if d < TIP and a not in used_g and b not in used_p:
                    used_g.add(a); used_p.add(b); s["tips"] += 1; s["err"] += d
    return hands, json.load(open(run + "/summary.json"))["mean_ms_per_frame"]

def row(seed, hand, s, ms):
    print("| %s | %s | %.1f %% | %.1f %% | %.1f | %.1f | %d | %.1f %% | %.2f |" % (
        seed, hand, 100.0 * s["tips"] / max(1, s["det"]), 100.0 * s["tips"] / (5 * s["frames"]),
        1000 * s["err"] / max(1, s["tips"]), 1000 * s["palm"] / max(1, s["matched"]), s["swaps"],
        100.0 * s["lr"] / max(1, s["matched"]), ms))

print("| seed | hand | tip precision | tip recall | matched tip error (mm) | palm error (mm) | identity swaps | left/right right | ms/frame |")
print("|---|---|---|---|---|---|---|---|---|")
total, ms_sum = {}, 0.0
for seed in seeds:
    hands, ms = score(seed)
    ms_sum += ms
    for s in hands:
        tot = total.setdefault(s["hand"], {k: 0 for k in KEYS})
        for k in KEYS: tot[k] += s[k]
        row(seed, s["hand"], s, ms)
for hand, s in total.items(): row("**all**", hand, s, ms_sum / len(seeds))
frames = max(s["frames"] for s in total.values())
swaps = sum(s["swaps"] for s in total.values())
print("identity swaps: %d in %d frames (%.1f per 1000 frames)" % (swaps, frames, 1000.0 * swaps / frames))
EOF
  exit 0
fi
[ ${#SEEDS[@]} -eq 0 ] && SEEDS=(511 512 513 514 515)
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
