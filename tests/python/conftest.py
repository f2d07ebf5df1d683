"""Shared fixtures of the Python bindings' tests (docs/python.md).

The tests run from ctest (tests/python/CMakeLists.txt), which sets PYTHONPATH to the build
tree's package and GAUSSHAND_CLI to the gausshand program; synthetic sequences are written
by that program's `synth` into pytest's temporary folder.
"""

import os
import subprocess

import pytest


def cli():
    path = os.environ.get("GAUSSHAND_CLI")
    if not path:
        pytest.fail("GAUSSHAND_CLI is not set: run the Python tests through ctest")
    return path


def run_cli(*args):
    """Runs `gausshand ARGS...`; fails the test with its stderr when it exits non-zero."""
    done = subprocess.run([cli(), *map(str, args)], capture_output=True, text=True)
    if done.returncode != 0:
        pytest.fail("gausshand %s failed (%d): %s" % (" ".join(map(str, args)), done.returncode, done.stderr))
    return done


def synth(folder, motion, frames, seed, *extra):
    run_cli("synth", "--out", folder, "--motion", motion, "--frames", frames, "--seed", seed,
            "--noise", "none", "--quiet", *extra)
    return str(folder)


@pytest.fixture(scope="session")
def synthetic_sequence(tmp_path_factory):
    """A short fingerwave sequence (320x240, ground truth with DOFs, one colour camera)."""
    return synth(tmp_path_factory.mktemp("seq") / "fingerwave", "fingerwave", 8, 3, "--cameras", 1)


@pytest.fixture(scope="session")
def short_sequence(tmp_path_factory):
    """Four frames of flexion and extension (320x240, ground truth with DOFs)."""
    return synth(tmp_path_factory.mktemp("seq") / "flexex1", "flexex1", 4, 5)


@pytest.fixture(scope="session")
def gesture_sequence(tmp_path_factory):
    """Open hand, then fist, at 10 fps: gesture start and end events within 32 frames."""
    return synth(tmp_path_factory.mktemp("seq") / "gestures", "gestures", 32, 7, "--fps", 10)
