"""gausshand: real-time model-based articulated hand tracking from depth images, on a CPU.

    import gausshand
    seq = gausshand.read_sequence("SEQ")     # len(seq), seq[i] -> Frame
    tracker = gausshand.Tracker()            # the shipped model, forest and gesture rules
    r = tracker.track(seq[0])                # or tracker.track(depth, intrinsics)
    r.hands[0].joints                        # (26, 3) float64, metres

Units are metres, radians and seconds; joints follow OpenXR XR_EXT_hand_tracking's order
(JOINT_NAMES). Errors are ValueError (bad arguments, malformed files), FileNotFoundError
(a named path that does not exist) and OSError (an output not written), with the
library's one-line message. The reference is docs/python.md.
"""

from ._gausshand import (
    __version__,
    JOINT_NAMES,
    Camera,
    ColorView,
    Frame,
    GuidanceOptions,
    Hand,
    OnlineScaleOptions,
    OptimizerOptions,
    PoseRecord,
    Sequence,
    Source,
    Tracker,
    TrackerOptions,
    TrackResult,
    available_sources,
    eval,
    export_gltf,
    fit_quality,
    models_dir,
    open_source,
    read_poses,
    read_sequence,
    write_poses,
)

__all__ = [
    "JOINT_NAMES",
    "Camera",
    "ColorView",
    "Frame",
    "GuidanceOptions",
    "Hand",
    "OnlineScaleOptions",
    "OptimizerOptions",
    "PoseRecord",
    "Sequence",
    "Source",
    "Tracker",
    "TrackerOptions",
    "TrackResult",
    "available_sources",
    "eval",
    "export_gltf",
    "fit_quality",
    "models_dir",
    "open_source",
    "read_poses",
    "read_sequence",
    "write_poses",
]
