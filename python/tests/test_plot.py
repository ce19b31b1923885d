"""capsim.plot: the figure of a multi-trial run has its three panels, one line per trial plus the
desired path and the mean, labels in mm and rad, and is written as PDF, SVG and PNG at the size and
DPI asked for; an open-loop run draws the capsule and the EPM's track; a sweep's figure has every
run, the mean per value and the sd over the trials; bad arguments are one line and exit 2."""
import os
import struct
import subprocess

import pytest

import capsim
from capsim import plot

SOURCE = os.environ.get("CAPSIM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("CAPSIM_BINARY_DIR", os.path.join(SOURCE, "build"))


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("plot") / "line"
    scene = capsim.load_scene(os.path.join(SOURCE, "scenes", "line.yaml"), {"run.duration": 8.0})
    capsim.run(scene, out=out, trials=3)
    return str(out)


def test_the_figure_draws_every_trial_the_desired_path_and_the_mean(run_dir):
    fig, trials = plot.figure(run_dir)
    assert trials == 3
    path, lateral, heading = fig.axes
    assert len(path.lines) == trials + 2          # desired, the trials, their mean
    assert len(lateral.lines) == trials + 2       # the trials, the mean, the zero line
    assert len(heading.lines) == trials + 1
    assert len(path.patches) == 2                 # the 1 and 3 sd bands
    assert path.get_xlabel() == "x (mm)" and path.get_ylabel() == "y (mm)"
    assert lateral.get_ylabel() == "lateral deviation (mm)"
    assert heading.get_ylabel() == "heading error (rad)"
    assert path.get_aspect() == 1.0               # equal axes
    labels = [t.get_text() for t in path.get_legend().get_texts()]
    assert "desired" in labels and "mean of 3 trials" in labels
    # the desired path is dashed, the trials solid
    assert path.lines[0].get_linestyle() == "--" and path.lines[1].get_linestyle() == "-"


def test_one_trial_folder_draws_that_trial(run_dir):
    _, trials = plot.figure(os.path.join(run_dir, "trial_1"))
    assert trials == 1


def test_pdf_svg_and_png_are_written_at_the_size_asked(run_dir, tmp_path):
    for ext, magic in (("pdf", b"%PDF"), ("svg", b"<?xml"), ("png", b"\x89PNG")):
        out = str(tmp_path / f"fig.{ext}")
        assert plot.main([run_dir, "--out", out, "--size", "5x6", "--dpi", "100"]) == 0
        data = open(out, "rb").read()
        assert data.startswith(magic), ext
        if ext == "svg":
            text = data.decode()
            assert "lateral deviation (mm)" in text and "heading error (rad)" in text  # text, not paths
        if ext == "png":
            width, height = struct.unpack(">II", data[16:24])
            assert (width, height) == (500, 600)


def test_bad_arguments_are_one_line_and_exit_2(run_dir, tmp_path, capsys):
    assert plot.main([run_dir, "--out", str(tmp_path / "fig.jpg")]) == 2
    assert plot.main([run_dir, "--out", str(tmp_path / "f.pdf"), "--size", "0x5"]) == 2
    assert plot.main([run_dir, "--out", str(tmp_path / "f.pdf"), "--dpi", "-1"]) == 2
    assert plot.main([str(tmp_path), "--out", str(tmp_path / "f.pdf")]) == 2
    err = capsys.readouterr().err.strip().split("\n")
    assert len(err) == 4 and all(line.startswith("capsim.plot: ") for line in err)
    assert not (tmp_path / "f.pdf").exists()


def test_an_open_loop_run_draws_the_capsule_and_the_epm_track(tmp_path):
    out = tmp_path / "drag"
    done = subprocess.run([os.path.join(BINARY, "capsim"), "run", os.path.join(SOURCE, "scenes", "drag.yaml"),
                           "--set", "run.duration=1.0", "--out", str(out)], capture_output=True)
    assert done.returncode == 0, done.stderr
    fig, trials = plot.figure(str(out))
    assert trials == 1
    path, heights = fig.axes
    labels = [t.get_text() for t in path.get_legend().get_texts()]
    assert labels == ["capsule", "EPM centre"]           # not "desired": nothing is desired here
    assert len(path.lines) == 2 and path.get_aspect() == 1.0
    assert heights.get_xlabel() == "t (s)" and heights.get_ylabel() == "z (mm)"


@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "s"
    capsim.sweep(os.path.join(SOURCE, "scenes", "line.yaml"), {"tether.bending_stiffness": [1e-5, 1e-4, 1e-3]},
                 trials=2, out=out, jobs=2, overrides={"run.duration": 6.0})
    return str(out)


def test_a_sweep_draws_each_run_and_the_mean_and_sd_per_value(sweep_dir, tmp_path):
    fig = plot.sweep_figure(sweep_dir, "tether.bending_stiffness", ["lateral_deviation"], logx=True)
    mean_ax, max_ax = fig.axes                          # the prefix: its _mean_ and _max_ columns
    assert mean_ax.get_ylabel() == "mean lateral deviation (mm)"
    assert max_ax.get_ylabel() == "max lateral deviation (mm)"
    table = capsim.read_sweep(sweep_dir)
    runs, means = mean_ax.lines[0], mean_ax.lines[1]
    assert len(runs.get_xdata()) == 6 and runs.get_marker() == "o"     # every run
    assert list(means.get_xdata()) == [1e-5, 1e-4, 1e-3]                # one mean per value
    expected = table.groupby("tether.bending_stiffness")["lateral_deviation_mean_mm"].mean().to_numpy()
    assert means.get_ydata() == pytest.approx(expected)
    assert len(mean_ax.collections) == 1 and len(mean_ax.collections[0].get_segments()) == 3  # sd bars
    assert mean_ax.get_xscale() == "log"
    out = str(tmp_path / "sweep.svg")
    assert plot.main([sweep_dir, "--x", "tether.bending_stiffness", "--out", out]) == 0
    assert "mean heading error (rad)" in open(out).read()


def test_a_sweep_figure_with_a_bad_key_is_one_line_and_exit_2(sweep_dir, tmp_path, capsys):
    assert plot.main([sweep_dir, "--out", str(tmp_path / "f.pdf")]) == 2        # no --x
    assert plot.main([sweep_dir, "--x", "nope", "--out", str(tmp_path / "f.pdf")]) == 2
    assert plot.main([sweep_dir, "--x", "tether.bending_stiffness", "--y", "nope", "--out", str(tmp_path / "f.pdf")]) == 2
    err = capsys.readouterr().err.strip().split("\n")
    assert len(err) == 3 and all(line.startswith("capsim.plot: ") for line in err)
    assert not (tmp_path / "f.pdf").exists()


def test_the_bands_are_centred_on_the_mean_path_and_as_wide_as_the_spread(run_dir):
    import numpy as np
    fig, trials = plot.figure(run_dir)
    path = fig.axes[0]
    logs = [plot._windowed(capsim.read_log(os.path.join(d, "log.csv")),
                           __import__("json").load(open(os.path.join(d, "summary.json")))["metric_window_s"])
            for d in plot.trial_dirs(run_dir)]
    lateral = np.array([log["lateral_deviation"] for log in logs])
    for patch, k in zip(path.patches, (3, 1)):
        xy = patch.get_xy()[:-1] / 1e3           # the closing vertex repeats the first
        n = len(xy) // 2
        left, right = xy[:n], xy[n:][::-1]
        # the band's middle is the desired path moved by the mean lateral deviation; its width 2 k sd
        hx, hy = logs[0]["des_hx"], logs[0]["des_hy"]
        normal = np.c_[-hy, hx] / np.hypot(hx, hy)[:, None]
        offset = ((left + right) / 2 - np.c_[logs[0]["des_x"], logs[0]["des_y"]]) * normal
        assert offset.sum(axis=1) == pytest.approx(lateral.mean(axis=0), abs=1e-9)
        assert np.hypot(*(left - right).T) == pytest.approx(2 * k * lateral.std(axis=0), abs=1e-9)
