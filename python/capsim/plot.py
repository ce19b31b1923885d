"""Figures of a run or a sweep through matplotlib, as the paper's Fig. 6 and 7 show them.

    python3 -m capsim.plot RUN_DIR --out FIG.pdf [--size 7x5] [--dpi 300]
    python3 -m capsim.plot SWEEP_DIR --x tether.bending_stiffness [--y a,b] [--logx] --out FIG.pdf

RUN_DIR is what `capsim run` (or capsim.run) wrote: a folder of trial_<k>/ folders (every trial
is drawn) or one trial's folder. The format follows FIG's extension (pdf, svg, png). One figure,
three panels:
  - the path in the plane, equal axes: the desired path dashed, each trial's path thin, their mean
    bold, and about the mean path the spread of the lateral deviation over the trials shaded at one
    and three standard deviations (as the paper shades its runs);
  - the lateral deviation against x (against the distance along the path where the path turns
    back in x, as a lumen's does): each trial, their mean;
  - the heading error in radians, against the same.
Only the metric window is drawn (summary.json's metric_window_s: from the end of the start-up
transient to the end of the path, over which the summary's figures are taken); units are mm and
rad. An open-loop run (no desired path) draws the capsule's path and the EPM centre's track in
the plane, and their heights against time.

A sweep's folder (sweep.csv) draws one panel per summary figure (--y, default the mean lateral
deviation and heading error) against the swept key --x: every run a small marker, the mean over
its trials a large one joined by a line, one standard deviation over the trials as error bars.
Colours: Okabe-Ito (colour-blind safe).
"""
import argparse
import json
import os
import sys

import numpy as np

from . import read_log

OKABE_ITO = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000"]
MEAN = OKABE_ITO[1]                                   # vermillion: the mean over the trials
TRIALS = [OKABE_ITO[i] for i in (0, 2, 3, 4, 5, 6)]   # the trials' colours, never the mean's


def trial_dirs(run_dir):
    """The trial folders of a run folder (sorted by k), or [run_dir] for one trial's folder."""
    if not os.path.isdir(run_dir):
        raise FileNotFoundError(f"{run_dir}: no such folder: expected the folder of a run (its log.csv, or trial_<k>/log.csv)")
    subs = sorted((d for d in os.listdir(run_dir) if d.startswith("trial_") and
                   os.path.isfile(os.path.join(run_dir, d, "log.csv"))),
                  key=lambda d: int(d.split("_")[1]))
    if subs:
        return [os.path.join(run_dir, d) for d in subs]
    if os.path.isfile(os.path.join(run_dir, "log.csv")):
        return [run_dir]
    raise FileNotFoundError(f"{run_dir}: no log.csv and no trial_<k>/log.csv: expected the folder of a closed-loop run")


def _windowed(log, window):
    if "lateral_deviation" not in log:
        return log  # open loop: the whole run
    keep = np.isfinite(log["lateral_deviation"])
    if window is not None:
        keep &= (log["t"] >= window[0] - 1e-9) & (log["t"] <= window[1] + 1e-9)
    if not keep.any():
        raise ValueError("the log has no metric samples (a run shorter than its start-up transient)")
    return {k: v[keep] for k, v in log.items()}


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams.update({"font.size": 9, "axes.labelsize": 9, "legend.fontsize": 8, "lines.linewidth": 1.2,
                         "svg.fonttype": "none"})
    return plt


def open_loop_figure(logs, size=(7.0, 6.0), title=None):
    """An open-loop run's figure: the capsule's path and the EPM centre's track in the plane (equal
    axes), and both heights against time; one line each per trial."""
    plt = _pyplot()
    fig, (ax_path, ax_z) = plt.subplots(2, 1, figsize=size, gridspec_kw={"height_ratios": [2, 1]},
                                        constrained_layout=True)
    mm = 1e3
    for i, log in enumerate(logs):
        one = len(logs) == 1
        ax_path.plot(log["capsule_x"] * mm, log["capsule_y"] * mm, color=TRIALS[0], lw=1.2 if one else 0.7,
                     label="capsule" if i == 0 else None)
        ax_path.plot(log["epm_x"] * mm, log["epm_y"] * mm, "-.", color=OKABE_ITO[1], lw=1.0,
                     label="EPM centre" if i == 0 else None)
        ax_z.plot(log["t"], log["capsule_z"] * mm, color=TRIALS[0], lw=1.0, label="capsule" if i == 0 else None)
        ax_z.plot(log["t"], log["epm_z"] * mm, "-.", color=OKABE_ITO[1], lw=1.0, label="EPM centre" if i == 0 else None)
    ax_path.set_aspect("equal", adjustable="datalim")
    ax_path.set_xlabel("x (mm)")
    ax_path.set_ylabel("y (mm)")
    ax_path.legend(loc="best", frameon=False)
    ax_z.set_xlabel("t (s)")
    ax_z.set_ylabel("z (mm)")
    ax_z.legend(loc="best", frameon=False)
    if title:
        ax_path.set_title(title)
    return fig


def figure(run_dir, size=(7.0, 7.5), title=None):
    """The run's figure (matplotlib Figure) and the number of trials drawn."""
    plt = _pyplot()
    logs = []
    for d in trial_dirs(run_dir):
        summary = os.path.join(d, "summary.json")
        window = json.load(open(summary)).get("metric_window_s") if os.path.isfile(summary) else None
        logs.append(_windowed(read_log(os.path.join(d, "log.csv")), window))
    if any("des_x" not in log for log in logs):
        return open_loop_figure(logs, size=size, title=title), len(logs)
    n = min(len(log["t"]) for log in logs)
    logs = [{k: v[:n] for k, v in log.items()} for log in logs]  # trials stopped early: common part
    fig, (ax_path, ax_lat, ax_head) = plt.subplots(3, 1, figsize=size, gridspec_kw={"height_ratios": [2.2, 1, 1]},
                                                   constrained_layout=True)
    des_x, des_y = logs[0]["des_x"], logs[0]["des_y"]
    lateral = np.array([log["lateral_deviation"] for log in logs])  # signed, m
    sd = lateral.std(axis=0)
    mean_lateral = lateral.mean(axis=0)
    # the path's left normal from the desired heading (in the plane)
    hx, hy = logs[0]["des_hx"], logs[0]["des_hy"]
    norm = np.hypot(hx, hy)
    nx, ny = -hy / norm, hx / norm
    mm = 1e3
    for k, alpha in ((3, 0.18), (1, 0.35)):
        # about the mean path (the desired point moved by the mean lateral deviation along the
        # path's normal), k sd of the lateral deviation over the trials either side; the band as a
        # polygon: one side out, the other back
        left = np.c_[des_x + (mean_lateral + k * sd) * nx, des_y + (mean_lateral + k * sd) * ny]
        right = np.c_[des_x + (mean_lateral - k * sd) * nx, des_y + (mean_lateral - k * sd) * ny]
        poly = np.vstack([left, right[::-1]]) * mm
        ax_path.fill(poly[:, 0], poly[:, 1], color=OKABE_ITO[5], alpha=alpha, lw=0,
                     label=f"mean +- {k} sd over the trials")
    ax_path.plot(des_x * mm, des_y * mm, "--", color="black", lw=1.0, label="desired")
    for i, log in enumerate(logs):
        ax_path.plot(log["true_x"] * mm, log["true_y"] * mm, color=TRIALS[i % len(TRIALS)], lw=0.6,
                     alpha=0.8, label=f"trial {i}" if len(logs) <= 4 else None)
    mean_x = np.mean([log["true_x"] for log in logs], axis=0)
    mean_y = np.mean([log["true_y"] for log in logs], axis=0)
    ax_path.plot(mean_x * mm, mean_y * mm, color=MEAN, lw=1.8, label=f"mean of {len(logs)} trials")
    ax_path.set_aspect("equal", adjustable="datalim")
    # abscissa of the other panels: x while the desired path only moves forward in x, else the
    # distance along it
    if np.all(np.diff(des_x) >= -1e-9):
        along, along_label = des_x, "x of the desired point (mm)"
    else:
        along = np.r_[0, np.cumsum(np.hypot(np.diff(des_x), np.diff(des_y)))]
        along_label = "distance along the path (mm)"
    ax_path.set_xlabel("x (mm)")
    ax_path.set_ylabel("y (mm)")
    ax_path.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3, frameon=False)
    if title:
        ax_path.set_title(title)

    for i, log in enumerate(logs):
        ax_lat.plot(along * mm, log["lateral_deviation"] * mm, color=TRIALS[i % len(TRIALS)], lw=0.6, alpha=0.8)
    ax_lat.plot(along * mm, mean_lateral * mm, color=MEAN, lw=1.6, label="mean")
    ax_lat.axhline(0, color="black", lw=0.6, ls="--")
    ax_lat.set_xlabel(along_label)
    ax_lat.set_ylabel("lateral deviation (mm)")
    ax_lat.legend(loc="best", frameon=False)

    for i, log in enumerate(logs):
        ax_head.plot(along * mm, log["heading_error"], color=TRIALS[i % len(TRIALS)], lw=0.6, alpha=0.8)
    ax_head.plot(along * mm, np.mean([log["heading_error"] for log in logs], axis=0), color=MEAN, lw=1.6,
                 label="mean")
    ax_head.set_xlabel(along_label)
    ax_head.set_ylabel("heading error (rad)")
    ax_head.set_ylim(bottom=0)
    ax_head.legend(loc="best", frameon=False)
    return fig, len(logs)


LABELS = {"lateral_deviation_mean_mm": "mean lateral deviation (mm)",
          "lateral_deviation_max_mm": "max lateral deviation (mm)",
          "lateral_deviation_std_mm": "sd of the lateral deviation (mm)",
          "heading_error_mean_rad": "mean heading error (rad)",
          "heading_error_max_rad": "max heading error (rad)",
          "heading_error_std_rad": "sd of the heading error (rad)",
          "max_magnetic_force_N": "max magnetic force (N)",
          "max_barrier_contact_force_N": "max barrier contact force (N)",
          "real_time_factor": "real-time factor"}


def sweep_figure(table, x, ys=("lateral_deviation_mean_mm", "heading_error_mean_rad"), logx=False,
                 size=(6.0, 5.0), title=None):
    """A sweep's figure: one panel per summary figure of `ys` against the swept key `x`, every run
    a small marker, the mean over each value's trials a large one (joined), one sd as error bars.
    `table`: a sweep folder or capsim.read_sweep's DataFrame. Runs not ok are left out."""
    from . import read_sweep
    if not hasattr(table, "columns"):
        table = read_sweep(table)
    if x not in table.columns:
        raise ValueError(f"--x: no column '{x}' in the sweep's table (its swept keys: docs/sweeps.md)")
    columns = []
    for y in ys:  # a column, or a prefix such as lateral_deviation: its _mean_ and _max_ columns
        found = [y] if y in table.columns else (
            [c for c in table.columns if c.startswith(y + "_mean_")] + [c for c in table.columns if c.startswith(y + "_max_")])
        if not found:
            raise ValueError(f"--y: no column '{y}' (nor {y}_mean_*, {y}_max_*) in the sweep's table (docs/outputs.md)")
        columns += found
    ys = columns
    ok = table[table["status"].isin(["ok", "expect-failed"])]
    if ok.empty:
        raise ValueError("sweep: no run that ran to its end (every status is failed, error or pending)")
    plt = _pyplot()
    fig, axes = plt.subplots(len(ys), 1, figsize=size, sharex=True, constrained_layout=True, squeeze=False)
    for ax, y in zip(axes[:, 0], ys):
        ax.plot(ok[x], ok[y], "o", ms=3, color=OKABE_ITO[0], alpha=0.6, label="each trial")
        g = ok.groupby(x)[y]
        mean, sd, count = g.mean(), g.std(ddof=0), g.count()
        ax.errorbar(mean.index, mean.values, yerr=sd.values, fmt="s-", ms=6, color=MEAN, capsize=3, lw=1.2,
                    label=f"mean +- sd over {int(count.max())} trial(s)")
        ax.set_ylabel(LABELS.get(y, y))
        if logx:
            ax.set_xscale("log")
        ax.legend(loc="best", frameon=False)
    axes[-1, 0].set_xlabel(x)
    if title:
        axes[0, 0].set_title(title)
    return fig


def _save(fig, out, dpi):
    ext = os.path.splitext(out)[1].lower().lstrip(".")
    fig.savefig(out, dpi=dpi, format=ext)
    import matplotlib.pyplot as plt
    plt.close(fig)


def _check_out(out):
    ext = os.path.splitext(out)[1].lower().lstrip(".")
    if ext not in ("pdf", "svg", "png"):
        raise ValueError(f"{out}: expected a .pdf, .svg or .png file name")


def save(run_dir, out, size=(7.0, 7.5), dpi=200, title=None):
    """Writes the run's figure to `out` (pdf, svg or png by its extension); returns the trials drawn."""
    _check_out(out)
    fig, trials = figure(run_dir, size=size, title=title)
    _save(fig, out, dpi)
    return trials


def save_sweep(sweep_dir, out, x, ys=("lateral_deviation_mean_mm", "heading_error_mean_rad"), logx=False,
               size=(6.0, 5.0), dpi=200, title=None):
    """Writes the sweep's figure to `out` (pdf, svg or png); returns the runs drawn."""
    _check_out(out)
    fig = sweep_figure(sweep_dir, x, ys, logx=logx, size=size, title=title)
    runs = len(fig.axes[0].lines[0].get_xdata())
    _save(fig, out, dpi)
    return runs


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m capsim.plot", description=__doc__.split("\n\n")[0])
    p.add_argument("run_dir", help="a run's folder (all its trials), one trial's, or a sweep's")
    p.add_argument("--out", required=True, help="figure file: .pdf, .svg or .png")
    p.add_argument("--size", default=None, help="width x height in inches (default 7x7.5; a sweep's 6x5)")
    p.add_argument("--x", default=None, help="a sweep: the swept key on the x axis")
    p.add_argument("--y", default="lateral_deviation_mean_mm,heading_error_mean_rad",
                   help="a sweep: summary figures, one panel each, comma-separated")
    p.add_argument("--logx", action="store_true", help="a sweep: x axis in decades")
    p.add_argument("--dpi", type=float, default=200, help="resolution of a png (default 200)")
    p.add_argument("--title", default=None)
    a = p.parse_args(argv)
    is_sweep = os.path.isfile(os.path.join(a.run_dir, "sweep.csv"))
    size = a.size or ("6x5" if is_sweep else "7x7.5")
    try:
        w, h = (float(x) for x in size.lower().split("x"))
        if not (w > 0 and h > 0 and np.isfinite(w) and np.isfinite(h)):
            raise ValueError
    except ValueError:
        print(f"capsim.plot: --size: expected WIDTHxHEIGHT in inches, both > 0, got '{size}'", file=sys.stderr)
        return 2
    if not (a.dpi > 0 and np.isfinite(a.dpi)):
        print(f"capsim.plot: --dpi: expected a number > 0, got {a.dpi}", file=sys.stderr)
        return 2
    if is_sweep and not a.x:
        print(f"capsim.plot: --x: {a.run_dir} is a sweep: expected the swept key to plot against", file=sys.stderr)
        return 2
    try:
        if is_sweep:
            runs = save_sweep(a.run_dir, a.out, a.x, [y for y in a.y.split(",") if y], logx=a.logx, size=(w, h),
                              dpi=a.dpi, title=a.title)
            print(f"{a.out}: {runs} run(s)")
        else:
            trials = save(a.run_dir, a.out, size=(w, h), dpi=a.dpi, title=a.title)
            print(f"{a.out}: {trials} trial(s)")
    except (OSError, ValueError, ImportError) as e:
        print(f"capsim.plot: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
