"""The capsim Python module: scenes load and fail as the CLI's do, a run writes what `capsim run`
writes (bit for bit), and the stepped world is deterministic."""
import json
import os
import subprocess

import numpy as np
import pytest

import capsim

SOURCE = os.environ.get("CAPSIM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("CAPSIM_BINARY_DIR", os.path.join(SOURCE, "build"))


def scene_path(name):
    return os.path.join(SOURCE, "scenes", name)


def test_a_scene_loads_with_overrides():
    scene = capsim.load_scene(scene_path("sine.yaml"), {"tether.links": 20, "run.duration": 5.0})
    assert scene.tether_links == 20
    assert scene.duration == 5.0
    assert scene.dt == 0.002
    assert scene.closed_loop
    assert not capsim.load_scene(scene_path("drag.yaml")).closed_loop


def test_a_bad_key_raises_naming_the_file_and_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    original = open(scene_path("line.yaml")).read()
    text = original.replace("  links: 30", "  linkz: 30").replace("../urdf/", os.path.join(SOURCE, "urdf") + "/")
    assert "linkz" in text
    bad.write_text(text)
    with pytest.raises(capsim.InputError) as e:
        capsim.load_scene(bad)
    message = str(e.value)
    assert "bad.yaml:" in message and "tether.linkz" in message and "\n" not in message
    with pytest.raises(capsim.InputError, match="tether.links"):
        capsim.load_scene(scene_path("line.yaml"), {"tether.links": 0})
    with pytest.raises(capsim.InputError):
        capsim.load_scene(tmp_path / "missing.yaml")
    assert issubclass(capsim.InputError, ValueError)


def test_a_run_writes_what_the_cli_writes(tmp_path):
    sets = {"run.duration": 8.0}
    result = capsim.run(capsim.load_scene(scene_path("line.yaml"), sets), out=tmp_path / "py", trials=1)
    cli = tmp_path / "cli"
    # exit 1: the scene's bounds, set for the full run, may fail on 8 s; the files are written
    done = subprocess.run([os.path.join(BINARY, "capsim"), "run", scene_path("line.yaml"), "--set", "run.duration=8.0",
                           "--trials", "1", "--out", str(cli)], capture_output=True)
    assert done.returncode in (0, 1), done.stderr
    assert (tmp_path / "py" / "log.csv").read_bytes() == (cli / "log.csv").read_bytes()
    ours = result.summary
    theirs = json.loads((cli / "summary.json").read_text())
    for timing in ("wall_time_s", "real_time_factor"):
        ours.pop(timing), theirs.pop(timing)
    assert ours == theirs
    assert result.log["t"][0] == 0.0 and len(result.log["t"]) == len(result.log["true_x"]) > 300
    assert result.stopped == []


def test_several_trials_pool_as_the_cli_does(tmp_path):
    scene = capsim.load_scene(scene_path("line.yaml"), {"run.duration": 8.0})
    result = capsim.run(scene, out=tmp_path / "py", trials=2)
    assert len(result.logs) == 2 and result.summary["pooled"]
    assert [t["seed"] for t in result.summary["trials"]] == [1, 2]
    cli = tmp_path / "cli"
    done = subprocess.run([os.path.join(BINARY, "capsim"), "run", scene_path("line.yaml"), "--set", "run.duration=8.0",
                           "--trials", "2", "--out", str(cli)], capture_output=True)
    assert done.returncode in (0, 1), done.stderr
    for k in range(2):
        assert (tmp_path / "py" / f"trial_{k}" / "log.csv").read_bytes() == (cli / f"trial_{k}" / "log.csv").read_bytes()
    theirs = json.loads((cli / "summary.json").read_text())
    assert result.summary["lateral_deviation_mean_mm"] == theirs["lateral_deviation_mean_mm"]


def test_the_stepped_world_is_deterministic_and_reports_its_state():
    scene = capsim.load_scene(scene_path("drag.yaml"))
    a, b = capsim.Simulator(scene), capsim.Simulator(scene)
    q0 = a.q.copy()
    assert q0.shape == (6,)
    for _ in range(200):
        assert a.step(q0) == "ok"
        assert b.step() == "ok"  # holds the last targets: q0
    assert a.state_hash == b.state_hash
    assert a.time == pytest.approx(200 * scene.dt)
    assert a.capsule_position.shape == (3,) and a.capsule_quaternion.shape == (4,)
    assert a.tether_link_positions.shape == (scene.tether_links, 3)
    assert np.linalg.norm(a.magnetic_force) > 0.1      # the EPM pulls the capsule up to the plate
    assert a.capsule_contact_force[2] > 0               # which carries it
    a.reset()
    assert a.time == 0.0 and a.steps == 0
    with pytest.raises(capsim.InputError, match="6 joint angles"):
        a.step(np.zeros(3))
