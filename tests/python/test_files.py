"""poses.jsonl, eval, fit quality and glTF export through the Python bindings, on tracked
results and on the files they were written to (docs/python.md, "API")."""

import json

import numpy as np

import gausshand


def test_poses_round_trip_eval_fit_quality_and_gltf(short_sequence, tmp_path):
    seq = gausshand.read_sequence(short_sequence)
    tracker = gausshand.Tracker()
    results = [tracker.track(frame) for frame in seq]
    path = tmp_path / "poses.jsonl"
    gausshand.write_poses(path, results)
    records = gausshand.read_poses(path)
    assert len(records) == len(results)
    for a, b in zip(records, results):
        assert a.frame == b.frame
        np.testing.assert_array_equal(a.hands[0].joints, b.hands[0].joints)
        assert a.hands[0].gestures == b.hands[0].gestures
        assert json.loads(a.to_json())["frame"] == a.frame
    assert gausshand.read_poses(tmp_path)[0].frame == 0  # the folder holding poses.jsonl

    report = gausshand.eval(short_sequence, results)
    assert report == gausshand.eval(short_sequence, str(path))
    assert report["frames"] == 4 and report["failed_frames"] == 0
    assert 0 < report["mean_fingertip_error_mm"] < 30
    assert set(report["fraction_below_mm"]) >= {"10", "50", "100"}
    assert len(report["frame_fingertip_error_mm"]) == 4 and "fingertip" in report["table"]
    assert gausshand.eval(short_sequence + "/groundtruth.jsonl", results)["frames"] == 4

    quality = gausshand.fit_quality(short_sequence, results)
    assert quality["scored_frames"] == 4 and 0 < quality["e3d_mm"] < 10

    glb = tmp_path / "hand.glb"
    summary = gausshand.export_gltf(results, glb)
    assert summary["frames"] == 4 and summary["tracked_frames"] == 4 and summary["vertices"] > 0
    data = glb.read_bytes()
    assert data[:4] == b"glTF" and len(data) == summary["bytes"]
    skeleton = gausshand.export_gltf(str(path), tmp_path / "skeleton.gltf", surface="skeleton")
    assert skeleton["vertices"] == 0 and json.loads((tmp_path / "skeleton.gltf").read_text())["asset"]
