#!/usr/bin/env python3
"""Writes the colon phantom of scenes/colon.yaml from its centreline (python3 standard library only).

The lumen is a tube of constant inner radius around a centreline that lies in a horizontal plane:
straight runs joined by circular bends, each bend turning more than 90 degrees at a radius of
2-5 cm, as the colon's flexures do (about 180 cm long, 34.5-75 mm across, at least three turns
that commonly bend more than 90 degrees at 2-5 cm: the paper's motivation). The phantom here is
the first part of such a lumen, what the robot's workspace holds.

Outputs (deterministic; re-running gives byte-identical files):
  scenes/colon/lumen.obj   the tube's inner wall, METRES, open at both ends. Rings every STEP along
                           the centreline, SIDES facets round; every ring has one facet centred at
                           the top and one at the bottom (so the wall the capsule is pressed
                           against is a flat facet at the apothem RADIUS cos(pi / SIDES) from the
                           axis); triangles wound counter-clockwise seen from the axis (they face
                           it: mesh barriers are one-sided, scene key barriers[].mesh).
  scenes/colon/path.csv    the desired path for the closed loop: "x,y" (m) every PATH_STEP along the
                           centreline, from the capsule's start to END_MARGIN before the exit.

Usage: scripts/make_colon.py [OUTPUT_DIR]   (default: scenes/colon next to this script's repo)
"""
import math
import os
import sys

# ----------------------------------------------------------------------------- the centreline
ENTRANCE = (0.10, 0.0)     # m: where the lumen starts, heading +x
AXIS_Z = None              # set below: the axis height that puts the top facet at TOP_Z
TOP_Z = 0.030              # m: the upper wall's top facet, where the capsule is pressed (as the plates)
RADIUS = 0.023             # m: inner radius at the facets' vertices (46 mm diameter)
SIDES = 48                 # facets round
STEP = 0.004               # m between rings
# straight runs (length, m) and bends (turn, degrees: + left, - right; radius, m)
CENTRELINE = [
    ("straight", 0.13),
    ("bend", +100.0, 0.045),
    ("straight", 0.02),
    ("bend", -100.0, 0.045),
    ("straight", 0.04),
    ("bend", -100.0, 0.045),
    ("straight", 0.02),
    ("bend", +100.0, 0.045),
    ("straight", 0.10),
]
PATH_START = 0.10          # m along the centreline: the capsule's start (x = 0.2, as the sine's)
PATH_STEP = 0.005          # m between waypoints
END_MARGIN = 0.05          # m: the path ends this far before the exit

AXIS_Z = TOP_Z - RADIUS * math.cos(math.pi / SIDES)


def centreline_points(step):
    """(s, x, y, heading) every `step` of arc length (and at every segment's end)."""
    x, y, h = ENTRANCE[0], ENTRANCE[1], 0.0
    s = 0.0
    out = [(s, x, y, h)]
    for seg in CENTRELINE:
        if seg[0] == "straight":
            length = seg[1]
            n = max(1, int(math.ceil(length / step - 1e-9)))
            x0, y0 = x, y
            for i in range(1, n + 1):
                t = length * i / n
                out.append((s + t, x0 + t * math.cos(h), y0 + t * math.sin(h), h))
            x, y = out[-1][1], out[-1][2]
            s += length
        else:
            turn, r = math.radians(seg[1]), seg[2]
            length = abs(turn) * r
            side = 1.0 if turn > 0 else -1.0
            # centre of the bend: r to the left (+) or right (-) of the heading
            cx, cy = x - side * r * math.sin(h), y + side * r * math.cos(h)
            n = max(1, int(math.ceil(length / step - 1e-9)))
            h0 = h
            for i in range(1, n + 1):
                hh = h0 + turn * i / n
                out.append((s + length * i / n, cx + side * r * math.sin(hh), cy - side * r * math.cos(hh), hh))
            x, y, h = out[-1][1], out[-1][2], h0 + turn
            s += length
    return out


def fmt(v):
    return ("%.6f" % v).rstrip("0").rstrip(".") if abs(v) > 5e-7 else "0"


def write_lumen(path):
    rings = centreline_points(STEP)
    lines = ["# scripts/make_colon.py: the colon phantom's inner wall, metres; %d rings x %d facets\n" % (len(rings), SIDES)]
    for _, x, y, h in rings:
        # ring frame: t along the centreline, n horizontal to the left, z up
        nx, ny = -math.sin(h), math.cos(h)
        for k in range(SIDES):
            a = -math.pi / 2 + math.pi / SIDES + 2 * math.pi * k / SIDES  # from the bottom, toward the left
            lateral, up = RADIUS * math.cos(a), RADIUS * math.sin(a)
            lines.append("v %s %s %s\n" % (fmt(x + lateral * nx), fmt(y + lateral * ny), fmt(AXIS_Z + up)))
    def vid(i, k):
        return i * SIDES + (k % SIDES) + 1
    for i in range(len(rings) - 1):
        for k in range(SIDES):
            # seen from the axis (i, k) -> (i+1, k+1) -> (i, k+1) turns counter-clockwise
            lines.append("f %d %d %d\n" % (vid(i, k), vid(i + 1, k + 1), vid(i, k + 1)))
            lines.append("f %d %d %d\n" % (vid(i, k), vid(i + 1, k), vid(i + 1, k + 1)))
    with open(path, "w") as f:
        f.writelines(lines)


def write_path(path):
    pts = centreline_points(PATH_STEP)
    total = pts[-1][0]
    lines = ["# scripts/make_colon.py: the desired path along the colon phantom's centreline, x,y in m\n"]
    last = None
    for s, x, y, _ in pts:
        if s < PATH_START - 1e-9 or s > total - END_MARGIN + 1e-9:
            continue
        if last is not None and math.hypot(x - last[0], y - last[1]) < 1e-4:
            continue
        lines.append("%s,%s\n" % (fmt(x), fmt(y)))
        last = (x, y)
    with open(path, "w") as f:
        f.writelines(lines)
    return total


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "scenes", "colon")
    os.makedirs(out, exist_ok=True)
    write_lumen(os.path.join(out, "lumen.obj"))
    total = write_path(os.path.join(out, "path.csv"))
    pts = centreline_points(STEP)
    xs, ys = [p[1] for p in pts], [p[2] for p in pts]
    print("make_colon: centreline %.3f m, x %.3f..%.3f m, y %.3f..%.3f m, axis z %.5f m -> %s"
          % (total, min(xs), max(xs), min(ys), max(ys), AXIS_Z, os.path.normpath(out)))


if __name__ == "__main__":
    main()
