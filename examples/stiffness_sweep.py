"""A tether-stiffness sweep to a DataFrame and its figure: the sine's closed loop at bending
stiffnesses from 1e-5 to 1e-3 N m^2 (log-spaced), a few trials each, run by `capsim sweep`
(resumable: run it again with --out to finish a stopped sweep); the table grouped by stiffness,
and the figure with every run, the mean and the spread over the trials.

    PYTHONPATH=build/python python3 examples/stiffness_sweep.py [--values 5] [--trials 2]
        [--duration 65] [--out docs/images/example_stiffness_sweep.png] [--sweep results/example_sweep]
"""
import argparse
import os

import numpy as np

import capsim
from capsim import plot

HERE = os.path.dirname(os.path.abspath(__file__))
KEY = "tether.bending_stiffness"


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scene", default=os.path.join(HERE, "..", "scenes", "sine.yaml"))
    p.add_argument("--values", type=int, default=5, help="stiffnesses, log-spaced from 1e-5 to 1e-3 N m^2")
    p.add_argument("--trials", type=int, default=2)
    p.add_argument("--duration", type=float, default=None, help="simulated s per run (default: the scene's)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    p.add_argument("--sweep", default=None, help="the sweep's folder (default: a temporary one)")
    p.add_argument("--out", default=os.path.join(HERE, "..", "docs", "images", "example_stiffness_sweep.png"))
    a = p.parse_args()
    overrides = {} if a.duration is None else {"run.duration": a.duration}
    table = capsim.sweep(a.scene, {KEY: np.logspace(-5, -3, a.values)}, trials=a.trials, out=a.sweep,
                         jobs=a.jobs, overrides=overrides)
    columns = ["lateral_deviation_mean_mm", "lateral_deviation_max_mm", "heading_error_mean_rad"]
    print(table.groupby(KEY)[columns].agg(["mean", "std"]).to_string(float_format=lambda v: f"{v:.3g}"))
    print("status:", dict(table["status"].value_counts()))
    fig = plot.sweep_figure(table, KEY, ["lateral_deviation_mean_mm", "heading_error_mean_rad"], logx=True,
                            size=(6.0, 4.8), title=f"{os.path.basename(a.scene)}: tether bending stiffness (N m^2)")
    fig.savefig(a.out, dpi=110)
    print(a.out)


if __name__ == "__main__":
    main()
