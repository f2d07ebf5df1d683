"""The Python contract of ../shared/FORMATS.md ("Python") and docs/python.md on a small
synthetic sequence: reading, frame sources, tracking from frames and from NumPy images, the
result's types and units, options, threads. test_files.py has poses.jsonl, eval, fit
quality and glTF export."""

import threading

import numpy as np
import pytest

import gausshand


def test_read_sequence_gives_frames(synthetic_sequence):
    seq = gausshand.read_sequence(synthetic_sequence)
    assert len(seq) == 8
    assert seq.fps == 30.0 and seq.handedness == "right" and seq.has_ground_truth
    frame = seq[3]
    assert isinstance(frame, gausshand.Frame)
    assert frame.index == 3 and frame.time == pytest.approx(3 / 30.0)
    assert frame.depth.dtype == np.float32 and frame.depth.shape == (240, 320)
    assert not frame.depth.flags.writeable
    valid = frame.depth[frame.depth > 0]
    assert 0.2 < valid.min() < valid.max() < 1.5  # metres: a hand in front of the camera
    cam = frame.camera
    assert (cam.width, cam.height, cam.kind) == (320, 240, "depth") and cam.fx > 0
    np.testing.assert_array_equal(cam.world_from_camera, np.eye(4))
    assert len(frame.color_views) == 1
    image = frame.color_views[0].image
    assert image.dtype == np.uint8 and image.max() > 0
    assert image.shape == (frame.color_views[0].camera.height, frame.color_views[0].camera.width, 3)
    assert [f.index for f in seq] == list(range(8))
    assert seq[-1].index == 7
    gt = seq.ground_truth()
    assert len(gt) == 8 and gt[0]["hands"][0]["joints"].shape == (26, 3)
    assert gt[0]["hands"][0]["dofs"].shape == (26,)
    labels = seq.labels(0)
    assert labels.dtype == np.uint8 and labels.shape == (240, 320) and labels.max() > 0


def test_open_source_iterates_frames(synthetic_sequence):
    assert "sequence" in gausshand.available_sources()
    seq = gausshand.read_sequence(synthetic_sequence)
    with gausshand.open_source(synthetic_sequence) as source:
        assert source.camera.width == 320 and "sequence" in source.description
        frames = list(source)
    assert [f.index for f in frames] == list(range(8)) and source.dropped_frames == 0
    for f in frames:
        np.testing.assert_array_equal(f.depth, seq[f.index].depth)
    assert list(source) == []  # closed


def check_hand(hand):
    assert hand.joints.shape == (26, 3) and hand.joints.dtype == np.float64
    assert hand.rotations.shape == (26, 4)
    np.testing.assert_allclose(np.linalg.norm(hand.rotations, axis=1), 1.0, atol=1e-12)
    assert hand.radii.shape == (26,) and (hand.radii > 0).all() and (hand.radii < 0.03).all()
    assert hand.dofs.shape == (26,)
    assert hand.fingertips.shape == (5, 3)
    np.testing.assert_array_equal(hand.fingertips, hand.joints[[5, 10, 15, 20, 25]])
    assert isinstance(hand.tracked, bool) and 0.0 <= hand.confidence <= 1.0
    assert isinstance(hand.gestures, list) and all(isinstance(g, str) for g in hand.gestures)
    assert set(hand.gestures) <= set(hand.gesture_scores)


def test_tracker_tracks_a_sequence_frame(synthetic_sequence):
    seq = gausshand.read_sequence(synthetic_sequence)
    tracker = gausshand.Tracker()
    assert tracker.gestures_enabled and "open" in tracker.gesture_names
    gt = seq.ground_truth()
    errors = []
    for i in range(len(seq)):
        r = tracker.track(seq[i])
        assert isinstance(r, gausshand.TrackResult) and r.frame == i
        assert r.hand_found and len(r.hands) == 1
        check_hand(r.hands[0])
        assert isinstance(r.events, list) and all(isinstance(e, dict) for e in r.events)
        assert r.timing_ms["total"] > 0
        tips = r.hands[0].fingertips
        errors.append(np.linalg.norm(tips - gt[i]["hands"][0]["joints"][[5, 10, 15, 20, 25]], axis=1).mean())
    # Tracking by itself from the first frame of a clean synthetic hand: within a few cm.
    assert np.mean(errors) < 0.03, errors
    assert r.tracked and r.confidence > 0.5


def test_track_numpy_images(synthetic_sequence):
    seq = gausshand.read_sequence(synthetic_sequence)
    frame = seq[0]
    cam = frame.camera
    intrinsics = {"fx": cam.fx, "fy": cam.fy, "cx": cam.cx, "cy": cam.cy}
    unit = cam.depth_unit_m  # synth writes 0.1 mm units
    units = np.round(frame.depth / unit).astype(np.uint16)
    tracker = gausshand.Tracker()

    def fresh():
        # reset() + reset_shape(): the tracker behaves as a new one (tested by the equalities).
        tracker.reset()
        tracker.reset_shape()
        return tracker

    by_frame = fresh().track(frame)
    by_uint16 = fresh().track(units, intrinsics, depth_unit=unit)
    by_float = fresh().track(frame.depth.copy(), gausshand.Camera(cam.fx, cam.fy, cam.cx, cam.cy))

    class Intrinsics:
        fx, fy, cx, cy = cam.fx, cam.fy, cam.cx, cam.cy

    by_object = fresh().track(frame.depth.astype(np.float64), Intrinsics())
    # The frame as read from its PNG and the same depth units given as uint16: the same
    # metres, bit for bit, and the same joints.
    np.testing.assert_array_equal(by_uint16.hands[0].joints, by_frame.hands[0].joints)
    np.testing.assert_array_equal(by_float.hands[0].joints, by_frame.hands[0].joints)
    np.testing.assert_array_equal(by_object.hands[0].joints, by_frame.hands[0].joints)
    np.testing.assert_array_equal(gausshand.Tracker().track(frame).hands[0].joints, by_frame.hands[0].joints)
    # The same metres in half the unit.
    by_half = fresh().track((units * 2).astype(np.uint16), intrinsics, depth_unit=unit / 2)
    np.testing.assert_array_equal(by_half.hands[0].joints, by_frame.hands[0].joints)
    # uint16 depth is millimetres unless the unit is given (or the camera's depth_unit_m).
    depth_mm = np.round(frame.depth * 1000).astype(np.uint16)
    f = gausshand.Frame(depth_mm, intrinsics, index=4, time=0.2)
    assert f.depth.dtype == np.float32 and f.camera.width == 320 and f.index == 4 and f.camera.depth_unit_m == 0.001
    np.testing.assert_array_equal(f.depth, (depth_mm.astype(np.float64) * 0.001).astype(np.float32))
    g = gausshand.Frame(units, gausshand.Camera(cam.fx, cam.fy, cam.cx, cam.cy, depth_unit_m=unit))
    np.testing.assert_array_equal(g.depth, frame.depth)
    # Index and time count the tracker's frames unless given.
    t = gausshand.Tracker()
    assert [t.track(depth_mm, intrinsics).frame for _ in range(2)] == [0, 1]
    r = t.track(depth_mm, intrinsics, index=10, time=2.5)
    assert (r.frame, r.time) == (10, 2.5)


def test_options_as_keywords_or_object(synthetic_sequence):
    seq = gausshand.read_sequence(synthetic_sequence)
    options = gausshand.TrackerOptions(max_lost_frames=7)
    options.optimizer.max_evaluations = 12
    options.guidance.enabled = False
    assert options.optimizer.max_evaluations == 12 and not options.guidance.enabled
    tracker = gausshand.Tracker(options=options, finger_resets=False, gestures=False)
    used = tracker.options
    assert used.max_lost_frames == 7 and used.optimizer.max_evaluations == 12
    assert not used.guidance.enabled and not used.finger_resets
    assert not tracker.gestures_enabled
    r = tracker.track(seq[0])
    assert r.hands and r.hands[0].gestures == [] and r.events == []
    left = gausshand.Tracker(handedness="left")
    assert left.handedness == "left"
    assert gausshand.TrackerOptions(score_candidates=False, max_planes=0).max_planes == 0


def test_threads_match_a_sequential_run(synthetic_sequence):
    seq = gausshand.read_sequence(synthetic_sequence)
    frames = [seq[i] for i in range(3)]

    def run(out):
        tracker = gausshand.Tracker()
        out.extend(tracker.track(f).hands[0].joints for f in frames)

    sequential = []
    run(sequential)
    results = [[], []]
    threads = [threading.Thread(target=run, args=(r,)) for r in results]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in results:
        assert len(r) == 3
        for a, b in zip(r, sequential):
            np.testing.assert_array_equal(a, b)


def test_module_facts():
    import os

    assert gausshand.__version__.count(".") == 2
    assert len(gausshand.JOINT_NAMES) == 26 and gausshand.JOINT_NAMES[0] == "palm"
    assert gausshand.JOINT_NAMES[25] == "little_tip"
    assert os.path.isfile(os.path.join(gausshand.models_dir(), "hand_sog.json"))
