"""The examples/ scripts run from a fresh build and write their figures (on short runs here; the
figures in docs/images come from their default arguments)."""
import os
import subprocess
import sys

import pytest

SOURCE = os.environ.get("CAPSIM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
EXAMPLES = os.path.join(SOURCE, "examples")


def run_example(name, *args):
    done = subprocess.run([sys.executable, os.path.join(EXAMPLES, name), *args], capture_output=True, text=True,
                          env=dict(os.environ))
    assert done.returncode == 0, done.stderr
    return done.stdout


@pytest.mark.parametrize("name,args,expect", [
    ("reproduce_fig6_7.py", ["--trials", "2", "--scene", os.path.join(SOURCE, "scenes", "line.yaml")],
     "lateral deviation"),
    ("stiffness_sweep.py", ["--values", "2", "--trials", "1", "--duration", "8", "--jobs", "2",
                            "--scene", os.path.join(SOURCE, "scenes", "line.yaml")], "status: {'ok': 2}"),
    ("custom_controller.py", ["--duration", "12"], "lateral deviation after the start-up"),
])
def test_each_example_writes_its_figure(tmp_path, name, args, expect):
    out = tmp_path / "figure.png"
    stdout = run_example(name, *args, "--out", str(out))
    assert expect in stdout
    data = out.read_bytes()
    assert data.startswith(b"\x89PNG") and len(data) > 10000


def test_the_custom_controller_tracks_the_sine():
    out = run_example("custom_controller.py", "--duration", "40", "--out", os.devnull)
    mean_mm = float(out.split("mean ")[1].split(" mm")[0])
    assert mean_mm < 3.0  # the PI law on the EPM's position: 1.8 mm over the sine's 40 s
