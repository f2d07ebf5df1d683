"""Bad input through the Python bindings: wrong dtypes, shapes, strides, NaN depth, missing
and malformed files, bad intrinsics and options. Each gives a Python exception with the
library's one-line message (docs/python.md, "Errors"), never a crash, and leaves the tracker
usable."""

import shutil

import numpy as np
import pytest

import gausshand

INTRINSICS = {"fx": 224.5, "fy": 230.5, "cx": 160.0, "cy": 120.0}


@pytest.fixture(scope="module")
def tracker():
    return gausshand.Tracker()


@pytest.fixture(scope="module")
def depth_mm(synthetic_sequence):
    return np.round(gausshand.read_sequence(synthetic_sequence)[0].depth * 1000).astype(np.uint16)


def test_wrong_dtypes_are_rejected(tracker):
    for dtype in (np.int32, np.uint8, np.int16, np.complex64):
        with pytest.raises(ValueError, match="dtype must be uint16 .* or float32 .*, not " + np.dtype(dtype).name):
            tracker.track(np.zeros((240, 320), dtype), INTRINSICS)
    with pytest.raises(ValueError, match="dtype"):
        tracker.track(np.zeros((240, 320), ">u2"), INTRINSICS)  # big-endian
    with pytest.raises(ValueError, match="must be a NumPy array"):
        tracker.track([[0, 1], [2, 3]], INTRINSICS)


def test_wrong_shapes_are_rejected(tracker):
    with pytest.raises(ValueError, match="2-D array"):
        tracker.track(np.zeros((240, 320, 1), np.uint16), INTRINSICS)
    with pytest.raises(ValueError, match="2-D array"):
        tracker.track(np.zeros(320, np.float32), INTRINSICS)
    with pytest.raises(ValueError, match="empty"):
        tracker.track(np.zeros((0, 320), np.uint16), INTRINSICS)
    with pytest.raises(ValueError, match="the image is 160x120 but the camera is 320x240"):
        tracker.track(np.zeros((120, 160), np.uint16), dict(INTRINSICS, width=320, height=240))


def test_non_contiguous_arrays_are_read_with_their_strides(tracker, depth_mm):
    wide = np.zeros((240, 640), np.uint16)
    wide[:, ::2] = depth_mm
    strided = wide[:, ::2]
    assert not strided.flags.c_contiguous
    a = gausshand.Tracker().track(strided, INTRINSICS)
    b = gausshand.Tracker().track(np.ascontiguousarray(strided), INTRINSICS)
    np.testing.assert_array_equal(a.hands[0].joints, b.hands[0].joints)
    transposed = np.asfortranarray(depth_mm)
    c = gausshand.Tracker().track(transposed, INTRINSICS)
    np.testing.assert_array_equal(c.hands[0].joints, b.hands[0].joints)


def test_bad_depth_values_are_rejected(tracker, depth_mm):
    depth = depth_mm.astype(np.float32) / 1000
    for value, word in ((np.nan, "NaN"), (np.inf, "infinite"), (-0.5, "negative")):
        bad = depth.copy()
        bad[17, 42] = value
        with pytest.raises(ValueError, match=word + r" value at pixel \(x=42, y=17\)"):
            tracker.track(bad, INTRINSICS)
    with pytest.raises(ValueError, match="depth_unit: applies to uint16 depth only"):
        tracker.track(depth, INTRINSICS, depth_unit=0.001)
    with pytest.raises(ValueError, match="depth_unit_m must be in"):
        tracker.track(depth_mm, INTRINSICS, depth_unit=2.0)
    # Nothing of that reached the tracker: it still tracks.
    assert tracker.track(depth_mm, INTRINSICS).hands


def test_bad_intrinsics_are_rejected(tracker, depth_mm):
    with pytest.raises(ValueError, match="intrinsics: fy missing"):
        tracker.track(depth_mm, {"fx": 200, "cx": 160, "cy": 120})
    with pytest.raises(ValueError, match="intrinsics: cx must be a number"):
        tracker.track(depth_mm, dict(INTRINSICS, cx="middle"))
    with pytest.raises(ValueError, match="fx and fy must be finite and positive"):
        tracker.track(depth_mm, dict(INTRINSICS, fx=-1))
    with pytest.raises(ValueError, match="intrinsics: fx missing"):
        tracker.track(depth_mm, object())
    with pytest.raises(ValueError, match="fx and fy must be finite and positive"):
        gausshand.Camera(0, 1, 2, 3)
    with pytest.raises(ValueError, match="rigid transform"):
        gausshand.Camera(200, 200, 160, 120, world_from_camera=np.ones((4, 4)))
    with pytest.raises(ValueError, match=r"must have shape \(4, 4\)"):
        gausshand.Camera(200, 200, 160, 120, world_from_camera=np.eye(3))


def test_missing_and_malformed_files_are_named(tmp_path, synthetic_sequence):
    missing = str(tmp_path / "no_such_sequence")
    with pytest.raises(FileNotFoundError, match="no_such_sequence: no such sequence folder"):
        gausshand.read_sequence(missing)
    (tmp_path / "broken").mkdir()
    (tmp_path / "broken" / "sequence.json").write_text('{"format": "gausshand.sequence", "version": 1, "fps": "x"}')
    with pytest.raises(ValueError, match="broken/sequence.json: "):
        gausshand.read_sequence(tmp_path / "broken")
    with pytest.raises(FileNotFoundError, match="no_such_sequence: no such sequence folder"):
        gausshand.open_source(missing)
    with pytest.raises(ValueError, match="kinect1"):
        gausshand.open_source("kinect1:99", timeout=0.1)
    with pytest.raises(ValueError, match="timeout_s must be > 0"):
        gausshand.open_source(synthetic_sequence, timeout=0)
    with pytest.raises(FileNotFoundError, match="nope.json: no such hand model file"):
        gausshand.Tracker(model=str(tmp_path / "nope.json"))
    with pytest.raises(FileNotFoundError, match="nope.bin: no such forest file"):
        gausshand.Tracker(forest=str(tmp_path / "nope.bin"))
    bad_model = tmp_path / "model.json"
    bad_model.write_text("{not json")
    with pytest.raises(ValueError, match="model.json"):
        gausshand.Tracker(model=str(bad_model))
    with pytest.raises(FileNotFoundError, match="poses.jsonl: no such file"):
        gausshand.read_poses(tmp_path / "poses.jsonl")
    bad_poses = tmp_path / "bad.jsonl"
    bad_poses.write_text('{"frame": 0, "hands": [{"joints": [[0, 0, 0]]}]}\n')
    with pytest.raises(ValueError, match=r"bad.jsonl:1: hands\[0\].joints"):
        gausshand.read_poses(bad_poses)
    with pytest.raises(ValueError, match=r"bad.jsonl:1: hands\[0\].joints"):
        gausshand.eval(synthetic_sequence, str(bad_poses))
    with pytest.raises(FileNotFoundError, match="no such sequence folder or groundtruth.jsonl"):
        gausshand.eval(missing, str(bad_poses))
    no_gt = tmp_path / "no_gt"
    shutil.copytree(synthetic_sequence, no_gt)
    (no_gt / "groundtruth.jsonl").unlink()
    with pytest.raises(FileNotFoundError, match="no_gt/groundtruth.jsonl: no such file"):
        gausshand.read_sequence(no_gt).ground_truth()
    with pytest.raises(FileNotFoundError, match="no_gt/groundtruth.jsonl: no such file"):
        gausshand.eval(no_gt, [])


def test_bad_arguments_elsewhere(tmp_path, synthetic_sequence, tracker):
    seq = gausshand.read_sequence(synthetic_sequence)
    with pytest.raises(IndexError, match="frame 8 out of range"):
        seq[8]
    with pytest.raises(TypeError, match="TrackerOptions has no field 'no_such_option'"):
        gausshand.Tracker(no_such_option=3)
    with pytest.raises(ValueError, match="TrackerOptions: "):
        gausshand.Tracker(max_lost_frames=-1)
    options = gausshand.TrackerOptions()
    options.optimizer.max_evaluations = 0
    with pytest.raises(ValueError, match="max_evaluations"):
        gausshand.Tracker(options=options)
    with pytest.raises(ValueError, match="handedness"):
        gausshand.Tracker(handedness="both")
    with pytest.raises(ValueError, match=r"dofs: must have shape \(26,\), has \(3,\)"):
        tracker.initialize(np.zeros(3))
    with pytest.raises(ValueError, match="dofs: must be finite"):
        tracker.initialize(np.full(26, np.nan))
    results = [tracker.track(seq[0])]
    with pytest.raises(ValueError, match="surface"):
        gausshand.export_gltf(results, tmp_path / "a.glb", surface="clay")
    with pytest.raises(OSError, match="no_dir"):
        gausshand.export_gltf(results, tmp_path / "no_dir" / "a.glb")
    with pytest.raises(OSError):
        gausshand.write_poses(tmp_path / "no_dir" / "poses.jsonl", results)
    with pytest.raises(TypeError, match="PoseRecord or TrackResult"):
        gausshand.write_poses(tmp_path / "p.jsonl", [1, 2])
    with pytest.raises(ValueError, match="poses: no frames"):
        gausshand.export_gltf([], tmp_path / "b.glb")
