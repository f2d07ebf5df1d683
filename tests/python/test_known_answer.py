"""Known answer: the Python Tracker gives what `gausshand track` writes. On a synthetic
sequence that holds static gestures in turn (open hand, then fist), both start from the ground truth of frame 0
(`--init-pose-from-gt`; Tracker.initialize) and track every frame with the defaults
(detection guidance, the shipped gesture rules); every hand's joints, rotations, radii and
DOFs agree to 1e-9, and the gestures and events are the same. eval's report is the one
`gausshand eval` writes."""

import json

import numpy as np

import gausshand
from conftest import run_cli


def test_python_tracker_matches_the_cli(gesture_sequence, tmp_path):
    out = tmp_path / "cli"
    run_cli("track", gesture_sequence, "--out", out, "--init-pose-from-gt", "--quiet")
    expected = gausshand.read_poses(out / "poses.jsonl")

    seq = gausshand.read_sequence(gesture_sequence)
    tracker = gausshand.Tracker(handedness=seq.handedness)
    tracker.initialize(seq.ground_truth()[0]["hands"][0]["dofs"])  # identity camera: world = camera
    results = [tracker.track(frame) for frame in seq]

    assert len(results) == len(expected) == 32
    events = []
    for r, e in zip(results, expected):
        assert r.frame == e.frame and r.time == e.time
        assert len(r.hands) == len(e.hands) == 1
        a, b = r.hands[0], e.hands[0]
        assert a.tracked == b.tracked and abs(a.confidence - b.confidence) < 1e-9
        for field in ("joints", "rotations", "radii", "dofs"):
            np.testing.assert_allclose(getattr(a, field), getattr(b, field), rtol=0, atol=1e-9, err_msg=field)
        assert a.gestures == b.gestures
        assert a.gesture_scores.keys() == b.gesture_scores.keys()
        for name in a.gesture_scores:
            assert abs(a.gesture_scores[name] - b.gesture_scores[name]) < 1e-9
        assert [(x["type"], x["name"], x["hand"]) for x in r.events] == \
            [(x["type"], x["name"], x["hand"]) for x in e.events]
        events += [(x["type"], x["name"]) for x in r.events]
    assert ("gesture_end", "open") in events and ("gesture_start", "fist") in events, events
    assert any(r.hands[0].gestures for r in results)

    report_path = tmp_path / "report.json"
    run_cli("eval", "--gt", gesture_sequence, "--pred", out / "poses.jsonl", "--out", report_path, "--quiet")
    cli_report = json.loads(report_path.read_text())
    report = gausshand.eval(gesture_sequence, results)
    assert_close(report, cli_report, "report")


def assert_close(a, b, where):
    """Equal, numbers within 1e-9, recursively through dicts and lists."""
    if isinstance(b, dict):
        assert set(b) <= set(a), where
        for key in b:
            assert_close(a[key], b[key], where + "." + key)
    elif isinstance(b, list):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_close(x, y, "%s[%d]" % (where, i))
    elif isinstance(b, float):
        assert abs(a - b) < 1e-9, where
    else:
        assert a == b, where
