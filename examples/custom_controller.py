"""A controller of your own, stepping the simulator from Python: a proportional-integral law on the
EPM's position (not the paper's force/torque Jacobian loop). Every 10 ms it reads the capsule and
puts the EPM's target above the desired point plus kp x the capsule's error plus ki x its integral
(the capsule rests off the EPM's axis, where the field's gradient balances friction: the integral
finds that offset), holds the EPM's height and orientation, and turns that into joint targets
through the EPM's Jacobian (damped least squares). The capsule's heading is left to the field (not
controlled). Draws the desired path, the capsule's and the EPM's tracks, and the lateral deviation.

    PYTHONPATH=build/python python3 examples/custom_controller.py [--scene scenes/sine.yaml]
        [--kp 1.0] [--ki 1.0] [--duration 40] [--out docs/images/example_custom_controller.png]
"""
import argparse
import os

import numpy as np

import capsim
from capsim import plot

HERE = os.path.dirname(os.path.abspath(__file__))


def rotation_error(R_now, R_goal):
    """The rotation vector (rad, W) that takes R_now to R_goal (small angles: the skew part)."""
    E = R_goal @ R_now.T
    return 0.5 * np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])


def quaternion_matrix(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scene", default=os.path.join(HERE, "..", "scenes", "sine.yaml"))
    p.add_argument("--kp", type=float, default=1.0, help="gain on the capsule's error (1)")
    p.add_argument("--ki", type=float, default=1.0, help="gain on its integral (1/s)")
    p.add_argument("--duration", type=float, default=40.0, help="simulated s")
    p.add_argument("--out", default=os.path.join(HERE, "..", "docs", "images", "example_custom_controller.png"))
    a = p.parse_args()

    scene = capsim.load_scene(a.scene)
    sim = capsim.Simulator(scene, seed=1)
    period = 0.01                                   # s, the control period
    every = int(round(period / scene.dt))
    z_epm = sim.epm_position[2]                     # held
    R_epm = quaternion_matrix(sim.epm_quaternion)   # held
    rows = []
    q_target = sim.q.copy()
    integral = np.zeros(3)
    for k in range(int(round(a.duration / scene.dt))):
        if k % every == 0:
            t = sim.time
            d = sim.desired(t)
            p_c = sim.capsule_magnet_position
            error = d["position"] - p_c
            error[2] = 0
            integral += error * period
            target = d["position"] + a.kp * error + a.ki * integral
            target[2] = z_epm
            v = (target - sim.epm_position) / 0.1  # reach the target in about 0.1 s
            w = rotation_error(quaternion_matrix(sim.epm_quaternion), R_epm) / 0.1
            J = sim.epm_jacobian()
            twist = np.r_[v, w]
            q_dot = J.T @ np.linalg.solve(J @ J.T + 1e-4 * np.eye(6), twist)
            q_target = sim.q + q_dot * period
            lateral, heading = sim.path_errors(p_c, sim.capsule_heading)
            rows.append([t, *d["position"], *p_c, *sim.epm_position, lateral, heading])
        status = sim.step(q_target)
        if status != "ok":
            print(f"stopped at t = {sim.time:.3f} s: {status}")
            break
    log = np.array(rows)
    t = log[:, 0]
    window = t >= scene.metric_window[0]
    lateral_mm = np.abs(log[window, 10]) * 1e3
    print(f"{len(t)} control ticks; lateral deviation after the start-up: mean {lateral_mm.mean():.2f} mm, "
          f"max {lateral_mm.max():.2f} mm")
    draw(log, a.out, f"kp {a.kp:g}, ki {a.ki:g}/s")
    print(a.out)


def draw(log, out, gains):
    plt = plot._pyplot()
    fig, (ax_path, ax_lat) = plt.subplots(2, 1, figsize=(6.5, 5.5), gridspec_kw={"height_ratios": [1.6, 1]},
                                          constrained_layout=True)
    mm = 1e3
    ax_path.plot(log[:, 1] * mm, log[:, 2] * mm, "--", color="black", lw=1.0, label="desired")
    ax_path.plot(log[:, 4] * mm, log[:, 5] * mm, color=plot.TRIALS[0], lw=1.2, label="capsule")
    ax_path.plot(log[:, 7] * mm, log[:, 8] * mm, "-.", color=plot.MEAN, lw=0.9, label="EPM centre")
    ax_path.set_aspect("equal", adjustable="datalim")
    ax_path.set_xlabel("x (mm)")
    ax_path.set_ylabel("y (mm)")
    ax_path.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3, frameon=False)
    ax_path.set_title(f"a PI law on the EPM's position ({gains}), stepped from Python")
    ax_lat.plot(log[:, 0], log[:, 10] * mm, color=plot.TRIALS[0], lw=1.0)
    ax_lat.axhline(0, color="black", lw=0.6, ls="--")
    ax_lat.set_xlabel("t (s)")
    ax_lat.set_ylabel("lateral deviation (mm)")
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
