#!/usr/bin/env python3
"""Writes the seed corpora of the libFuzzer harnesses into tests/fuzz/corpus/<loader>/.

Seeds are small valid files of each format (docs/sequences.md, docs/forest.md, docs/gestures.md)
plus a few near-misses; the shipped models are copied in as they are. Run from anywhere:
    python3 tests/fuzz/make_corpus.py
The output is committed; re-run only when a format changes.
"""
import json
import math
import os
import shutil
import struct
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORPUS = os.path.join(ROOT, "tests", "fuzz", "corpus")


def out(loader, name, data):
    d = os.path.join(CORPUS, loader)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def png(width, height, bit_depth, color_type, rows):
    """PNG bytes; rows is a list of raw scanline bytes (without filter byte)."""
    def chunk(kind, body):
        c = struct.pack(">I", len(body)) + kind + body
        return c + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    raw = b"".join(b"\x00" + r for r in rows)
    return (b"\x89PNG\r\n\x1a\n" +
            chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth, color_type, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def joints(z=0.45):
    return [[0.01 * (j % 5) - 0.02, 0.01 * (j // 5) - 0.03, z + 0.001 * j] for j in range(26)]


def main():
    # Hand models: the shipped ones.
    for m in ("hand_sog.json", "hand_sag.json"):
        with open(os.path.join(ROOT, "models", m), "rb") as f:
            out("hand_model", m, f.read())

    # sequence.json
    cam = {"name": "depth", "kind": "depth", "width": 320, "height": 240, "fx": 224.5,
           "fy": 230.5, "cx": 160.0, "cy": 120.0, "depth_unit_m": 0.001,
           "world_from_camera": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1],
           "frames": "depth/{:06d}.png"}
    seq = {"format": "gausshand.sequence", "version": 1, "fps": 30.0, "frame_count": 120,
           "cameras": [cam], "handedness": "right"}
    out("sequence", "depth_only.json", json.dumps(seq, indent=2))
    color = dict(cam, name="cam1", kind="color", frames="color/cam1/{:06d}.png",
                 world_from_camera=[1, 0, 0, 0.1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1])
    del color["depth_unit_m"]
    out("sequence", "two_cameras.json", json.dumps(dict(seq, cameras=[cam, color],
                                                        handedness="unknown")))
    out("sequence", "bad_fx.json", json.dumps(dict(seq, cameras=[dict(cam, fx=-1)])))

    # PNGs: 16-bit depth, 8-bit label, RGB, grey, RGBA.
    w, h = 8, 6
    out("png", "depth16.png", png(w, h, 16, 0, [b"".join(struct.pack(">H", 400 + x + 10 * y)
                                                        for x in range(w)) for y in range(h)]))
    out("png", "label8.png", png(w, h, 8, 0, [bytes((x + y) % 13 for x in range(w)) for y in range(h)]))
    out("png", "rgb8.png", png(w, h, 8, 2, [bytes(v for x in range(w) for v in (x * 30, y * 40, 90))
                                           for y in range(h)]))
    out("png", "rgba8.png", png(4, 3, 8, 6, [bytes([10, 20, 30, 255] * 4) for _ in range(3)]))
    out("png", "depth_320x240.png", png(320, 240, 16, 0, [struct.pack(">H", 500) * 320] * 240))

    # groundtruth.jsonl
    lines = [json.dumps({"frame": 0, "hands": [{"handedness": "right", "joints": joints(),
                                               "dofs": [0.0] * 26}], "gesture": "open"}),
             json.dumps({"frame": 1, "hands": [], "gesture": None}),
             json.dumps({"frame": 2, "hands": [{"handedness": "left", "joints": joints(0.5)}]})]
    out("groundtruth", "three_frames.jsonl", "\n".join(lines) + "\n")

    # poses.jsonl
    hand = {"id": 0, "handedness": "right", "tracked": True, "confidence": 0.93,
            "dofs": [0.0] * 26, "joints": joints(),
            "joint_rotations": [[0.0, 0.0, 0.0, 1.0]] * 26, "joint_radii": [0.01] * 26,
            "gestures": [{"name": "open", "score": 0.97, "active": True}]}
    recs = [{"frame": 0, "time_s": 0.0, "hands": [hand],
             "events": [{"type": "gesture_start", "name": "open", "hand": 0}],
             "timing_ms": {"total": 2.1}},
            {"frame": 1, "time_s": 0.033, "hands": [dict(hand, tracked=False)]},
            {"frame": 3, "time_s": 0.1, "hands": []}]
    out("poses", "three_records.jsonl", "\n".join(json.dumps(r) for r in recs) + "\n")
    # poses.jsonl of the classical mode: hands without a skeleton, and a skeleton hand with
    # its palm and fingertips.
    contour = {"id": 0, "handedness": "right", "tracked": True, "confidence": 1.0, "skeleton": False,
               "palm": [0.0, 0.03, 0.45], "fingertips": [[0.02, -0.05, 0.44], [0.0, -0.06, 0.44]],
               "gestures": [{"name": "count_2", "score": 0.4, "active": True}]}
    recs = [{"frame": 0, "time_s": 0.0, "hands": [contour], "timing_ms": {"total": 0.4}},
            {"frame": 1, "time_s": 0.033, "hands": [dict(contour, fingertips=[])]},
            {"frame": 2, "time_s": 0.066, "hands": [dict(hand, palm=[0.0, 0.03, 0.45],
                                                         fingertips=[[0.0, 0.0, 0.5]] * 5)]}]
    out("poses", "classic_records.jsonl", "\n".join(json.dumps(r) for r in recs) + "\n")

    # Hand mesh: the shipped WebXR right hand.
    os.makedirs(os.path.join(CORPUS, "hand_mesh"), exist_ok=True)
    shutil.copy(os.path.join(ROOT, "models", "webxr-generic-hand", "right.glb"),
                os.path.join(CORPUS, "hand_mesh", "right.glb"))
    out("hand_mesh", "empty.gltf", json.dumps({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
                                              "nodes": [{"name": "wrist"}]}))

    # Forest: two small trees (GHFOREST v1).
    def tree_bfs(depth):
        # Breadth-first: node k has children 2k+1, 2k+2 (= left, left + 1).
        n_internal = 2 ** depth - 1
        nodes, leaves = [], []
        for k in range(2 ** (depth + 1) - 1):
            if k < n_internal:
                nodes.append((0.02 * ((k % 3) - 1), 0.01, -0.01 * (k % 2), 0.0, 0.003 * k, 2 * k + 1, -1))
            else:
                leaf = len(leaves)
                dist = [0.5 / 12] * 13
                dist[k % 13] = 0.5
                leaves.append(dist)
                nodes.append((0, 0, 0, 0, 0, -1, leaf))
        return nodes, leaves

    def forest_bytes(trees, description=b"fuzz seed"):
        b = b"GHFOREST" + struct.pack("<IIIfI", 1, 13, len(trees), 10.0, len(description)) + description
        for nodes, leaves in trees:
            b += struct.pack("<II", len(nodes), len(leaves))
            for n in nodes:
                b += struct.pack("<fffffii", *n)
            for dist in leaves:
                for p in dist:
                    b += struct.pack("<H", int(round(p * 65535)))
        hsh = 1469598103934665603
        for c in b:
            hsh ^= c
            hsh = (hsh * 1099511628211) & 0xFFFFFFFFFFFFFFFF
        return b + struct.pack("<Q", hsh)
    out("forest", "two_trees.ghf", forest_bytes([tree_bfs(2), tree_bfs(3)]))
    out("forest", "stump.ghf", forest_bytes([tree_bfs(0)], b""))

    # Gesture rules and $1 templates: the shipped files (templates cut to three).
    with open(os.path.join(ROOT, "models", "gestures", "rules.json"), "rb") as f:
        out("gesture_rules", "rules.json", f.read())
    with open(os.path.join(ROOT, "models", "gestures", "dollar_templates.json")) as f:
        t = json.load(f)
    t["templates"] = t["templates"][:3]
    out("dollar_templates", "three.json", json.dumps(t))
    circle = [[math.cos(a / 10.0), math.sin(a / 10.0)] for a in range(63)]
    out("dollar_templates", "circle.json", json.dumps(
        {"format": "gausshand.dollar_templates", "version": 1,
         "templates": [{"name": "circle", "points": circle}, {"name": "line", "points": [[0, 0], [1, 1]]}]}))

    # Dynamic gesture HMMs: two shapes -> (2 + 1) * 7 = 21 symbols.
    m = 21
    def hmm(n):
        a = [[0.0] * n for _ in range(n)]
        for i in range(n):
            if i + 1 < n:
                a[i][i], a[i][i + 1] = 0.6, 0.4
            else:
                a[i][i] = 1.0
        b = [[1.0 / m] * m for _ in range(n)]
        return {"end_in_last_state": True, "pi": [1.0] + [0.0] * (n - 1), "a": a, "b": b}
    dyn = {"format": "gausshand.dynamic_gestures", "version": 1,
           "symbols": {"frames_per_symbol": 4, "still_speed_mps": 0.05, "shapes": ["closed", "open"]},
           "spotting": {"pre_roll_symbols": 2, "end_rest_symbols": 3, "min_active_symbols": 3,
                        "max_symbols": 40, "min_margin": 0.0},
           "models": [dict(hmm(3), name="closed-open-right"), dict(hmm(2), name="open-closed-left")],
           "garbage": dict(hmm(1), end_in_last_state=False)}
    out("dynamic_models", "two_models.json", json.dumps(dyn))

    # The bridge (docs/live.md): the shipped mapping, an OSC one with every field, and the
    # TCP protocol's command and ack lines (the harness tries each parser on every input).
    with open(os.path.join(ROOT, "models", "bridge", "robot_commands.json"), "rb") as f:
        out("bridge_mapping", "robot_commands.json", f.read())
    out("bridge_mapping", "osc.json", json.dumps(
        {"format": "gausshand.bridge_mapping", "version": 1,
         "target": {"protocol": "osc", "host": "127.0.0.1", "port": 9000, "ack": False,
                    "ack_timeout_s": 1.5, "connect_timeout_s": 0.5, "reconnect_min_s": 0.1,
                    "reconnect_max_s": 2.0, "osc_address": "/robot/cmd"},
         "commands": [{"event": "gesture_start", "gesture": "*", "hand": 0, "min_score": 0.8,
                       "command": "stop", "arguments": {"why": ["fist", 1, None, True]}}]}))
    out("bridge_mapping", "command_line.txt",
        '{"seq":7,"command":"move","arguments":{"direction":"forward"},"event":{"type":'
        '"dynamic_gesture","name":"closed_open_forward","hand":0,"frame":41,"time_s":1.37,"score":0.83}}')
    out("bridge_mapping", "ack_line.txt", '{"ack":7,"ok":false,"error":"busy"}')

    # Skin colour model (docs/multiview.md, "Skin colour model"): 4 x 4 bins, a skin peak
    # on one bin; a near-miss with a histogram one bin short.
    bins = 4
    skin = [0.02] * (bins * bins)
    skin[9] = 1.0 - 0.02 * (bins * bins - 1)
    background = [1.0 / (bins * bins)] * (bins * bins)
    model = {"format": "gausshand-skin-model", "version": 1, "bins": bins, "skin_prior": 0.3,
             "min_intensity": 0.12, "skin": skin, "background": background}
    out("skin_model", "small.json", json.dumps(model))
    out("skin_model", "short_histogram.json", json.dumps(dict(model, skin=skin[:-1])))


if __name__ == "__main__":
    main()
