"""The paper's Fig. 6 and 7 from scenes/sine.yaml: its closed loop run for several trials (noise
seeds 1, 2, ...), the summary against the paper's simulated figures, and the figure: the mean path
with one and three standard deviations shaded, desired path dashed; lateral deviation and heading
error along x.

    PYTHONPATH=build/python python3 examples/reproduce_fig6_7.py [--trials 4]
        [--out docs/images/example_fig6_7.png] [--run results/example_sine]
"""
import argparse
import os

import capsim
from capsim import plot

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scene", default=os.path.join(HERE, "..", "scenes", "sine.yaml"))
    p.add_argument("--trials", type=int, default=4)
    p.add_argument("--run", default=None, help="folder for the run's files (default: a temporary one)")
    p.add_argument("--out", default=os.path.join(HERE, "..", "docs", "images", "example_fig6_7.png"))
    a = p.parse_args()
    result = capsim.run(capsim.load_scene(a.scene), out=a.run, trials=a.trials)
    s = result.summary
    print(f"{a.trials} trials of {s['simulated_time_s'] / a.trials:.0f} s, {s['real_time_factor']:.0f}x real time")
    sine = os.path.basename(a.scene) == "sine.yaml"
    print(f"lateral deviation {s['lateral_deviation_mean_mm']:.2f} +- {s['lateral_deviation_std_mm']:.2f} mm "
          f"(max {s['lateral_deviation_max_mm']:.2f})" + ("; the paper's simulation 5.0 +- 4.3 (max 21.9)" if sine else ""))
    print(f"heading error {s['heading_error_mean_rad']:.3f} +- {s['heading_error_std_rad']:.3f} rad "
          f"(max {s['heading_error_max_rad']:.3f})" + ("; the paper's simulation 0.11 mean, 0.48 max" if sine else ""))
    for line in result.stopped:
        print(line)
    plot.save(result.out, a.out, size=(6.5, 7.0), dpi=110, title=f"{os.path.basename(a.scene)}, {a.trials} trials")
    print(a.out)


if __name__ == "__main__":
    main()
