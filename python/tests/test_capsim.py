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


def test_the_built_in_controller_stepped_from_python_is_the_cli_run(tmp_path):
    steps = 3000  # 6 s of the line at 2 ms: past its start-up transient
    scene = capsim.load_scene(scene_path("line.yaml"))
    sim = capsim.Simulator(scene, seed=2, controller=True)
    for _ in range(1000):
        assert sim.step() == "ok"
    assert sim.run(steps - 1000) == "ok"
    cli = tmp_path / "cli"
    done = subprocess.run([os.path.join(BINARY, "capsim"), "run", scene_path("line.yaml"), "--set",
                           f"run.duration={steps * scene.dt}", "--trials", "1", "--seed", "2", "--out", str(cli)],
                          capture_output=True)
    assert done.returncode in (0, 1), done.stderr
    theirs = json.loads((cli / "summary.json").read_text())
    assert sim.steps == theirs["steps"] == steps
    assert format(sim.state_hash, "016x") == theirs["state_hash"]
    ours = sim.metrics()
    assert ours["metric_samples"] == theirs["metric_samples"] > 0
    assert ours["lateral_deviation_mean_mm"] == theirs["lateral_deviation_mean_mm"]
    c = sim.control
    assert c["status"] == "ok" and c["desired_position"].shape == (3,) and c["joint_targets"].shape == (6,)
    log = capsim.read_log(cli / "log.csv")
    assert c["lateral_deviation"] == pytest.approx(log["lateral_deviation"][-1], abs=1e-9)
    with pytest.raises(capsim.InputError, match="built-in controller"):
        sim.step(sim.q)


def test_the_sensors_read_the_magnets_field_and_gravity():
    scene = capsim.load_scene(scene_path("line.yaml"))
    sim = capsim.Simulator(scene)
    assert sim.run(50) == "ok"
    s = sim.sensors
    assert s["hall_B"].shape == (2, 3) and len(s["hall_saturated"]) == 2
    # the EPM's field at the capsule, some tens of mT, and the IMU at near rest reading about g
    assert 1e-3 < np.linalg.norm(s["hall_B"][0]) < 1.0
    assert np.linalg.norm(s["accel"]) == pytest.approx(9.81, rel=0.2)
    with pytest.raises(capsim.InputError, match="built-in controller"):
        sim.control


def test_a_run_and_a_sweep_as_dataframes(tmp_path):
    pandas = pytest.importorskip("pandas")
    result = capsim.run(capsim.load_scene(scene_path("line.yaml"), {"run.duration": 2.0}), trials=2)
    frames = result.frames()
    assert isinstance(frames, pandas.DataFrame) and set(frames["trial"]) == {0, 1}
    assert len(frames) == len(result.logs[0]["t"]) + len(result.logs[1]["t"])
    assert np.array_equal(result.frame(1)["true_x"].to_numpy(), result.logs[1]["true_x"], equal_nan=True)
    table = capsim.sweep(scene_path("line.yaml"), {"tether.bending_stiffness": [1e-5, 1e-4]}, trials=2,
                         out=tmp_path / "sweep", jobs=2, overrides={"run.duration": 2.0})
    assert len(table) == 4
    assert list(table["tether.bending_stiffness"]) == [1e-5, 1e-5, 1e-4, 1e-4]
    assert list(table["seed"]) == [1, 2, 1, 2]
    assert table["steps"].dtype.kind in "iu" and (table["steps"] == 1000).all()
    assert table["status"].isin(["ok", "expect-failed"]).all()
    for k in range(4):
        summary = json.loads((tmp_path / "sweep" / "runs" / str(k) / "summary.json").read_text())
        assert table["state_hash"][k] == summary["state_hash"]
    with pytest.raises(capsim.InputError, match="tether.linkz"):
        capsim.sweep(scene_path("line.yaml"), {"tether.linkz": [1, 2]}, out=tmp_path / "bad")
