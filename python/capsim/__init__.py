"""CapSim from Python: load a scene, run its closed loop, or step its world yourself.

    import capsim
    scene = capsim.load_scene("scenes/sine.yaml", {"run.duration": 20})
    result = capsim.run(scene, out="results/sine", trials=2)
    result.summary["lateral_deviation_mean_mm"], result.log["true_x"]   # dict, numpy arrays

    sim = capsim.Simulator(scene)
    for _ in range(1000):
        status = sim.step(q_target)          # joint targets, rad; "ok" or why it stopped
        sim.capsule_position, sim.magnetic_force

Everything is SI (m, s, N, rad). The module is a thin layer over the libraries `capsim run` uses:
a run writes the same files and summary (python/tests checks them against the CLI's).
"""
import json
import os
import tempfile
from dataclasses import dataclass, field

import numpy as np

from ._capsim import InputError, Scene, Simulator, _load_scene, _run_trials

__all__ = ["InputError", "Scene", "Simulator", "RunResult", "load_scene", "run", "read_log"]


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
    if overrides is None:
        sets = []
    elif isinstance(overrides, dict):
        sets = [_override(k, v) for k, v in overrides.items()]
    else:
        sets = list(overrides)
    return _load_scene(os.fspath(path), sets)


def read_log(path):
    """A log.csv as {column name without its unit: numpy array} (units: docs/outputs.md)."""
    with open(path) as f:
        header = f.readline().rstrip("\n").split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    names = [h.split(" [")[0] for h in header]
    return {name: data[:, i] for i, name in enumerate(names)}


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


def run(scene, out=None, trials=None):
    """Runs the scene's closed loop for `trials` trials (default: the scene's run.trials; seeds
    run.seed, run.seed + 1, ...) into the folder `out` (default: a new temporary one), exactly as
    `capsim run SCENE --out OUT --trials K` does, and reads back what it wrote."""
    k = scene.trials if trials is None else int(trials)
    if k < 1:
        raise InputError(f"capsim.run: trials: expected at least 1, got {k}")
    out = tempfile.mkdtemp(prefix="capsim_") if out is None else os.fspath(out)
    os.makedirs(out, exist_ok=True)
    _, stopped = _run_trials(scene, out, k)
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    dirs = [out] if k == 1 else [os.path.join(out, f"trial_{i}") for i in range(k)]
    logs = [read_log(os.path.join(d, "log.csv")) for d in dirs]
    return RunResult(summary=summary, out=out, logs=logs, stopped=list(stopped))
