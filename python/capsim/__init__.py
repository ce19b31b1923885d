"""CapSim from Python: load a scene, run its closed loop, or step its world yourself.

    import capsim
    scene = capsim.load_scene("scenes/sine.yaml", {"run.duration": 20})
    result = capsim.run(scene, out="results/sine", trials=2)
    result.summary["lateral_deviation_mean_mm"], result.log["true_x"]   # dict, numpy arrays

    sim = capsim.Simulator(scene)
    for _ in range(1000):
        status = sim.step(q_target)          # joint targets, rad; "ok" or why it stopped
        sim.capsule_position, sim.magnetic_force, sim.sensors["hall_B"]

    sim = capsim.Simulator(scene, seed=3, controller=True)   # the scene's own closed loop
    sim.run(5000); sim.control["lateral_deviation"], sim.metrics()["lateral_deviation_mean_mm"]

    table = capsim.sweep("scenes/sine.yaml", {"tether.bending_stiffness": [1e-5, 1e-4]}, trials=2)
    table.groupby("tether.bending_stiffness")["lateral_deviation_mean_mm"].mean()   # pandas

Everything is SI (m, s, N, rad). The module is a thin layer over the libraries `capsim run` uses:
a run writes the same files and summary (python/tests checks them against the CLI's).
"""
import json
import os
import subprocess
import tempfile
from dataclasses import dataclass, field

import numpy as np

from . import _capsim
from ._capsim import InputError, Scene, _load_scene, _run_trials

__all__ = ["InputError", "Scene", "Simulator", "RunResult", "load_scene", "run", "read_log", "sweep",
           "read_sweep", "capsim_executable"]


def _pandas():
    try:
        import pandas
    except ImportError as e:
        raise ImportError("capsim: DataFrames need pandas (Debian's python3-pandas; scripts/setup installs it)") from e
    return pandas


def capsim_executable():
    """The capsim command line program this module was built with ($CAPSIM_EXE overrides it)."""
    exe = os.environ.get("CAPSIM_EXE") or os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "capsim")
    if not os.access(exe, os.X_OK):
        raise FileNotFoundError(f"{exe}: the capsim program is not there (build it: scripts/build full capsim; or set CAPSIM_EXE)")
    return os.path.normpath(exe)


class Simulator(_capsim.Simulator):
    __doc__ = _capsim.Simulator.__doc__

    def metrics(self):
        """The closed loop's summary metrics over the steps so far (summary.json's keys), a dict."""
        return json.loads(super().metrics())


def _override(key, value):
    """One --set argument: key.path=value, the value as YAML (Python's repr is YAML for numbers,
    bools become true/false, lists and dicts flow style)."""
    def yaml(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(yaml(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{" + ", ".join(f"{k}: {yaml(x)}" for k, x in v.items()) + "}"
        if isinstance(v, float):
            return repr(v)
        return str(v)
    return f"{key}={yaml(value)}"


def load_scene(path, overrides=None):
    """The scene at `path` with `overrides` ({"tether.links": 40} or ["tether.links=40"]) applied,
    checked as `capsim check` checks it; capsim.InputError names the file, line and key."""
    return _load_scene(os.fspath(path), _sets(overrides))


def _sets(overrides):
    """--set arguments from {"key": value} or ["key=value"] (or None)."""
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [_override(k, v) for k, v in overrides.items()]
    return list(overrides)


def read_log(path, frame=False):
    """A log.csv as {column name without its unit: numpy array} (units: docs/outputs.md), or with
    frame=True as a pandas DataFrame of those columns."""
    with open(path) as f:
        header = f.readline().rstrip("\n").split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    names = [h.split(" [")[0] for h in header]
    if frame:
        return _pandas().DataFrame(data, columns=names)
    return {name: data[:, i] for i, name in enumerate(names)}


def read_sweep(path):
    """A sweep's table (DIR/sweep.csv, or DIR itself) as a pandas DataFrame: one row per run, the
    swept keys' values and every summary figure as numbers (columns: docs/outputs.md)."""
    pandas = _pandas()
    csv = os.path.join(path, "sweep.csv") if os.path.isdir(path) else os.fspath(path)
    if not os.path.isfile(csv):
        raise FileNotFoundError(f"{csv}: no sweep.csv (expected the folder capsim sweep wrote)")
    table = pandas.read_csv(csv, keep_default_na=False, na_values=[""], dtype={"message": str, "status": str})
    table["message"] = table["message"].fillna("")
    return table


def sweep(scene_path, values, trials=1, out=None, jobs=1, overrides=None):
    """Runs `capsim sweep` over the product of `values` ({"tether.bending_stiffness": [1e-5, 1e-4]})
    with `trials` trials each (seeds run.seed + trial), `jobs` runs at a time, with `overrides` (as
    load_scene's) on every run, into `out` (default: a new temporary folder), and returns its table
    (read_sweep). Bad input raises capsim.InputError with the CLI's message."""
    out = tempfile.mkdtemp(prefix="capsim_sweep_") if out is None else os.fspath(out)
    args = [capsim_executable(), "sweep", os.fspath(scene_path), "--out", out, "--trials", str(int(trials)),
            "--jobs", str(int(jobs))]
    for key, vals in values.items():
        vals = list(vals) if isinstance(vals, (list, tuple, np.ndarray)) else [vals]
        args += ["--set", f"{key}=" + ",".join(repr(float(v)) if isinstance(v, (float, np.floating)) else str(v)
                                            for v in vals)]
    for a in _sets(overrides):
        args += ["--set", a]
    done = subprocess.run(args, capture_output=True, text=True)
    if done.returncode == 2:
        lines = done.stderr.strip().splitlines()
        raise InputError(lines[-1] if lines else "capsim sweep: bad input")
    if done.returncode not in (0, 1):
        raise RuntimeError(f"capsim sweep exited {done.returncode}: {done.stderr.strip()}")
    return read_sweep(out)


@dataclass
class RunResult:
    summary: dict                       # as summary.json (pooled over the trials)
    out: str                            # the folder the run wrote
    logs: list = field(default_factory=list)  # per trial, read_log of its log.csv
    stopped: list = field(default_factory=list)  # "trial k (seed s) stopped: ..." per stopped trial

    @property
    def log(self):
        """The first trial's log."""
        return self.logs[0]

    def frame(self, trial=0):
        """Trial `trial`'s log as a pandas DataFrame (columns without their units)."""
        return _pandas().DataFrame(self.logs[trial])

    def frames(self):
        """Every trial's log in one pandas DataFrame, with a `trial` column."""
        pandas = _pandas()
        return pandas.concat([pandas.DataFrame(log).assign(trial=k) for k, log in enumerate(self.logs)],
                             ignore_index=True)


def run(scene, out=None, trials=None, seed=None):
    """Runs the scene's closed loop for `trials` trials (default: the scene's run.trials; seeds
    seed, seed + 1, ..., default the scene's run.seed) into the folder `out` (default: a new
    temporary one), exactly as `capsim run SCENE --out OUT --trials K --seed S` does, and reads back
    what it wrote."""
    k = scene.trials if trials is None else int(trials)
    if k < 1:
        raise InputError(f"capsim.run: trials: expected at least 1, got {k}")
    out = tempfile.mkdtemp(prefix="capsim_") if out is None else os.fspath(out)
    os.makedirs(out, exist_ok=True)
    _, stopped = _run_trials(scene, out, k, seed)
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    dirs = [out] if k == 1 else [os.path.join(out, f"trial_{i}") for i in range(k)]
    logs = [read_log(os.path.join(d, "log.csv")) for d in dirs]
    return RunResult(summary=summary, out=out, logs=logs, stopped=list(stopped))
