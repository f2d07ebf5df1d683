"""The installed package: `cmake --install` of the build tree into a temporary prefix puts
gausshand/ and its dist-info into GAUSSHAND_PYTHON_INSTALL_DIR under it; a Python started
outside the source and build trees, with only PYTHONPATH at that folder, imports it (its
extension finding the installed gausshand libraries by RPATH), sees its metadata as pip
would, and tracks a frame the installed `gausshand synth` wrote."""

import os
import subprocess
import sys

CHECK = r"""
import importlib.metadata, os, sys
import numpy as np
import gausshand
prefix = sys.argv[1]
assert os.path.realpath(gausshand.__file__).startswith(os.path.realpath(prefix)), gausshand.__file__
assert importlib.metadata.version("gausshand") == gausshand.__version__
assert os.path.isfile(os.path.join(gausshand.models_dir(), "forest.bin"))
seq = gausshand.read_sequence(sys.argv[2])
r = gausshand.Tracker().track(seq[0])
assert r.hands and r.hands[0].joints.shape == (26, 3), r.message
print("installed gausshand", gausshand.__version__, "tracked", r.tracked)
"""


def test_installed_package_imports_and_tracks(tmp_path):
    build = os.environ["GAUSSHAND_BUILD_DIR"]
    package_dir = os.environ["GAUSSHAND_PYTHON_INSTALL_DIR"]
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", build, "--prefix", str(prefix)], check=True, capture_output=True)
    site = package_dir if os.path.isabs(package_dir) else str(prefix / package_dir)
    assert os.path.isfile(os.path.join(site, "gausshand", "__init__.py"))
    dist_info = [n for n in os.listdir(site) if n.startswith("gausshand-") and n.endswith(".dist-info")]
    assert len(dist_info) == 1
    metadata = open(os.path.join(site, dist_info[0], "METADATA")).read()
    assert "Name: gausshand\n" in metadata
    seq = tmp_path / "seq"
    subprocess.run([str(prefix / "bin" / "gausshand"), "synth", "--out", str(seq), "--motion", "flexex1",
                    "--frames", "2", "--seed", "1", "--quiet"], check=True)
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "GAUSSHAND_MODELS_DIR")}
    env["PYTHONPATH"] = site
    done = subprocess.run([sys.executable, "-c", CHECK, str(prefix), str(seq)], cwd=str(tmp_path), env=env,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "installed gausshand" in done.stdout
