#!/usr/bin/env python3
"""Writes the project's own meshes into urdf/meshes/ (python3 standard library only).

The arm's links are simple solids (cylinders and boxes) sized after docs/robot.md's link lengths. Each link
is described once here, in its URDF link frame, and used twice: as OBJ meshes (this script) and for the
link's mass, centre of mass and inertia (scripts/make_urdf.py imports LINK_SOLIDS), so the inertias are
those of the solids that are drawn.

Outputs (all deterministic; re-running gives byte-identical files):
  urdf/meshes/<link>.obj            visual mesh, 48-sided cylinders, MILLIMETRES (URDF scale 0.001)
  urdf/meshes/collision/<link>.obj  collision mesh, 12-sided cylinders, MILLIMETRES (URDF scale 0.001)
  urdf/meshes/capsule.obj           capsule shell: 20 mm diameter, 22 mm long, hemispherical ends,
                                    axis z, centred at the origin, METRES
  urdf/meshes/tether_link.obj       unit cylinder: length 1 along x (x in [-0.5, 0.5]), diameter 1,
                                    centred; scale by (link length, diameter, diameter) in metres

Usage: scripts/make_meshes.py [OUTPUT_DIR]   (default: urdf/meshes next to this script's repo)

Link frames are the URDF's (scripts/make_urdf.py): link i's frame is DH frame i-1 turned by
q_i + theta_offset_i about z_{i-1}, so link i reaches from its origin (joint i, axis z) to the next
joint at (a_i, 0, d_i). Each link gets a housing around its own joint axis and a segment to the next.
"""
import math
import os
import sys

# ----------------------------------------------------------------------------- solids
# A solid: (kind, dims, R, p) with R (3x3 rows) and p the pose of the solid's own frame in the link
# frame. kind 'cyl': dims (radius, length), axis = own z, centred. kind 'box': dims (sx, sy, sz), centred.
I3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
# Own z along the link's x (rotation about y by +90 deg): columns are the own axes in the link frame.
ZX = ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (-1.0, 0.0, 0.0))


def cyl_z(radius, z0, z1, x=0.0, y=0.0):
    """Cylinder about the link's z axis (through (x, y)), from z0 to z1, metres."""
    return ('cyl', (radius, z1 - z0), I3, (x, y, 0.5 * (z0 + z1)))


def box(lo, hi):
    """Axis-aligned box from corner lo to corner hi, metres."""
    size = tuple(h - l for l, h in zip(lo, hi))
    centre = tuple(0.5 * (l + h) for l, h in zip(lo, hi))
    return ('box', size, I3, centre)


# The EPM assembly (link 'epm', frame E: origin at the magnet centre, Ez = magnetization). Default mount
# (make_urdf.py, joint epm_mount): magnet centre EPM_OFFSET out along the flange axis Tz, Ez = Tx.
EPM_RADIUS = 0.0508   # m, 4 in diameter (docs/magnetics.md)
EPM_LENGTH = 0.1016   # m, 4 in long
EPM_OFFSET = 0.085    # m, magnet centre from the flange face along the flange axis (> EPM_RADIUS: clears it)
ADAPTER_HEIGHT = EPM_OFFSET - EPM_RADIUS  # m, flange face to the magnet's surface (touching, no overlap)
NDFEB_DENSITY = 7500.0     # kg/m^3, sintered NdFeB: V = 8.24e-4 m^3 -> 6.18 kg (docs/robot.md: ~6.2 kg)
ALUMINIUM_DENSITY = 2700.0 # kg/m^3, adapter


def epm_solids():
    """The magnet along Ez and the adapter block between it and the flange, in frame E.

    With the default mount R_TE = Ry(+90 deg): Ex = -Tz, Ey = Ty, Ez = Tx, and the flange face centre is
    at p_E = (+EPM_OFFSET, 0, 0). The adapter is a block from the flange face towards the magnet."""
    magnet = ('cyl', (EPM_RADIUS, EPM_LENGTH), I3, (0.0, 0.0, 0.0))
    x_face = EPM_OFFSET
    adapter = box((x_face - ADAPTER_HEIGHT, -0.04, -0.05), (x_face, 0.04, 0.05))
    return [(magnet, NDFEB_DENSITY), (adapter, ALUMINIUM_DENSITY)]


# Arm links, metres, in each link's URDF frame (DH: d1 .350, a1 .085, a2 .380, a3 .100, d4 .425, d6 .085).
# Links 2, 3 are rotated by their theta offsets at q = 0, so their segments run along their own +x.
# The solids of one link do not overlap (boxes start where the housing cylinder ends), so that the
# mass integrated in make_urdf.py is that of the drawn volume.
LINK_SOLIDS = {
    # fixed pedestal under joint 1
    'base_link': [cyl_z(0.12, 0.0, 0.15)],
    # joint-1 column up to the shoulder, shoulder block out to joint 2 at (0.085, 0, 0.350)
    'link1': [cyl_z(0.095, 0.15, 0.28), box((-0.06, -0.07, 0.28), (0.085, 0.07, 0.42))],
    # joint-2 housing (axis z, across the arm) beside the shoulder block, upper arm 0.380 along +x to
    # joint 3, offset along z so that it passes beside the elbow block of link 3
    'link2': [cyl_z(0.075, -0.16, -0.075), box((0.075, -0.06, -0.155), (0.38, 0.06, -0.08))],
    # joint-3 housing, elbow block 0.100 along +x to joint 4
    'link3': [cyl_z(0.065, -0.065, 0.065), box((0.065, -0.06, -0.06), (0.10, 0.06, 0.06))],
    # forearm: 0.425 along its own axis (joint 4) to the wrist centre, ends short of the wrist housing
    'link4': [cyl_z(0.055, 0.06, 0.36)],
    # wrist housing about joint 5 at the wrist centre
    'link5': [cyl_z(0.048, -0.05, 0.05)],
    # joint-6 shaft from the wrist to the flange plate at z = 0.077
    'link6': [cyl_z(0.035, 0.05, 0.077)],
    # tool flange plate (ISO 9409-1-31.5 size), its face at the flange frame origin
    'flange': [cyl_z(0.0315, -0.008, 0.0)],
}
ARM_LINKS = list(LINK_SOLIDS.keys())


# ----------------------------------------------------------------------------- triangulation
def _apply(R, p, v):
    return tuple(R[i][0] * v[0] + R[i][1] * v[1] + R[i][2] * v[2] + p[i] for i in range(3))


def _rot(R, v):
    return tuple(R[i][0] * v[0] + R[i][1] * v[1] + R[i][2] * v[2] for i in range(3))


class Mesh:
    """Triangles with per-vertex normals, OBJ out. Counter-clockwise faces seen from outside."""

    def __init__(self):
        self.v, self.n, self.f = [], [], []

    def add(self, verts, normals, tris):
        base = len(self.v)
        self.v += verts
        self.n += normals
        self.f += [tuple(base + i for i in t) for t in tris]

    def write(self, path, header, unit_scale):
        with open(path, 'w', newline='\n') as out:
            for line in header:
                out.write('# ' + line + '\n')
            for v in self.v:
                out.write('v %.6f %.6f %.6f\n' % tuple(_clean(c * unit_scale) for c in v))
            for n in self.n:
                out.write('vn %.6f %.6f %.6f\n' % tuple(_clean(c) for c in n))
            for t in self.f:
                out.write('f %d//%d %d//%d %d//%d\n' % (t[0] + 1, t[0] + 1, t[1] + 1, t[1] + 1,
                                                       t[2] + 1, t[2] + 1))


def _clean(x):
    # no "-0.000000" in the files, so output does not depend on the sign of rounding noise
    return 0.0 if abs(x) < 5e-7 else x


def add_cylinder(mesh, radius, length, R, p, segments):
    """Closed cylinder, own axis z, centred; smooth side normals, flat caps."""
    h = 0.5 * length
    ring = [(math.cos(2 * math.pi * k / segments), math.sin(2 * math.pi * k / segments))
            for k in range(segments)]
    verts, normals, tris = [], [], []
    for c, s in ring:  # side: bottom, top per segment
        for z in (-h, h):
            verts.append(_apply(R, p, (radius * c, radius * s, z)))
            normals.append(_rot(R, (c, s, 0.0)))
    for k in range(segments):
        k1 = (k + 1) % segments
        b0, t0, b1, t1 = 2 * k, 2 * k + 1, 2 * k1, 2 * k1 + 1
        tris += [(b0, b1, t1), (b0, t1, t0)]
    mesh.add(verts, normals, tris)
    for z, sign in ((h, 1.0), (-h, -1.0)):  # caps: centre + ring
        verts = [_apply(R, p, (0.0, 0.0, z))] + [_apply(R, p, (radius * c, radius * s, z))
                                                 for c, s in ring]
        normals = [_rot(R, (0.0, 0.0, sign))] * (segments + 1)
        if sign > 0:
            tris = [(0, 1 + k, 1 + (k + 1) % segments) for k in range(segments)]
        else:
            tris = [(0, 1 + (k + 1) % segments, 1 + k) for k in range(segments)]
        mesh.add(verts, normals, tris)


def add_box(mesh, size, R, p):
    """Box, centred, flat faces."""
    hx, hy, hz = (0.5 * s for s in size)
    for axis in range(3):
        for sign in (1.0, -1.0):
            n = [0.0, 0.0, 0.0]
            n[axis] = sign
            u, w = (axis + 1) % 3, (axis + 2) % 3  # (u, w, n) right-handed
            half = (hx, hy, hz)
            corners = []
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                c = [0.0, 0.0, 0.0]
                c[axis] = sign * half[axis]
                c[u] = a * half[u] * sign  # flip u on the negative face to keep CCW outward
                c[w] = b * half[w]
                corners.append(_apply(R, p, tuple(c)))
            mesh.add(corners, [_rot(R, tuple(n))] * 4, [(0, 1, 2), (0, 2, 3)])


def add_solid(mesh, solid, segments):
    kind, dims, R, p = solid
    if kind == 'cyl':
        add_cylinder(mesh, dims[0], dims[1], R, p, segments)
    else:
        add_box(mesh, dims, R, p)


def add_capsule(mesh, radius, length, rings, segments):
    """Cylinder of total length `length` with hemispherical ends of `radius`, axis z, centred."""
    half_cyl = 0.5 * length - radius
    assert half_cyl >= 0
    # latitude rows from the south pole to the north pole; the two equator rows are duplicated at
    # z = -half_cyl and +half_cyl so the straight part has exactly radial normals
    rows = []
    for i in range(rings + 1):  # southern hemisphere, -90 .. 0 deg
        phi = -0.5 * math.pi + 0.5 * math.pi * i / rings
        rows.append((phi, -half_cyl))
    for i in range(rings + 1):  # northern hemisphere, 0 .. 90 deg
        phi = 0.5 * math.pi * i / rings
        rows.append((phi, half_cyl))
    verts, normals = [], []
    for phi, zc in rows:
        for k in range(segments):
            th = 2 * math.pi * k / segments
            n = (math.cos(phi) * math.cos(th), math.cos(phi) * math.sin(th), math.sin(phi))
            verts.append((radius * n[0], radius * n[1], zc + radius * n[2]))
            normals.append(n)
    tris = []
    for r in range(len(rows) - 1):
        for k in range(segments):
            k1 = (k + 1) % segments
            a, b = r * segments + k, r * segments + k1
            c, d = (r + 1) * segments + k1, (r + 1) * segments + k
            if r == 0:  # pole row collapses to a point: one triangle per segment
                tris.append((a, c, d))
            elif r == len(rows) - 2:
                tris.append((a, b, d))
            else:
                tris += [(a, b, c), (a, c, d)]
    mesh.add(verts, normals, tris)


# ----------------------------------------------------------------------------- main
def main(argv):
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out = argv[1] if len(argv) > 1 else os.path.join(repo, 'urdf', 'meshes')
    os.makedirs(os.path.join(out, 'collision'), exist_ok=True)
    made_by = 'made by scripts/make_meshes.py (CapSim); do not edit, re-run the script'
    solids = dict(LINK_SOLIDS)
    solids['epm'] = [s for s, _ in epm_solids()]
    for name, link_solids in solids.items():
        for sub, segments, what in (('', 48, 'visual'), ('collision', 12, 'collision')):
            mesh = Mesh()
            for solid in link_solids:
                add_solid(mesh, solid, segments)
            header = [made_by, '%s mesh of link %s in its URDF link frame, unit: millimetre '
                      '(URDF <mesh scale="0.001 0.001 0.001">)' % (what, name)]
            mesh.write(os.path.join(out, sub, name + '.obj'), header, 1000.0)
    mesh = Mesh()
    add_capsule(mesh, 0.010, 0.022, 12, 48)
    mesh.write(os.path.join(out, 'capsule.obj'),
               [made_by, 'capsule shell: 20 mm diameter x 22 mm long, hemispherical ends, '
                'axis z, centred at the origin; unit: metre'], 1.0)
    mesh = Mesh()
    add_cylinder(mesh, 0.5, 1.0, ZX, (0.0, 0.0, 0.0), 24)
    mesh.write(os.path.join(out, 'tether_link.obj'),
               [made_by, 'tether link: unit cylinder, length 1 along x (x in [-0.5, 0.5]), '
                'diameter 1, centred; scale by (length, diameter, diameter) in metres'], 1.0)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
