#!/usr/bin/env python3
"""Writes urdf/rv6sdl.urdf from docs/robot.md's DH table and the link solids of make_meshes.py.

Why generated: the joint origins are the DH transforms regrouped exactly (below), printed with 17
significant digits, and the inertias are integrated from the very solids that are drawn. Edit this
script (or make_meshes.py), not the URDF. python3 standard library only; deterministic output.

DH (standard): X_{i-1,i} = Rz(theta_i + off_i) Tz(d_i) Tx(a_i) Rx(alpha_i), frame 6 = the flange.
Regrouped so that every revolute joint turns about its own z after a fixed origin:
  X_0,6 = Rz(off_1) Rz(q_1) [Tz(d_1) Tx(a_1) Rx(alpha_1) Rz(off_2)] Rz(q_2) ... Rz(q_6) [Tz(d_6) Tx(a_6) Rx(alpha_6)]
so joint i's origin is xyz = (a_{i-1}, 0, d_{i-1}), R = Rx(alpha_{i-1}) Rz(off_i) (joint 1: Rz(off_1)), and
the fixed joint `flange` carries Tz(d_6) Tx(a_6) Rx(alpha_6). The theta offsets are thus in the zero
pose: at q = 0 the URDF is the DH arm at theta = offset. Link i's frame is DH frame i-1 turned by
q_i + off_i about z_{i-1}.

Usage: scripts/make_urdf.py [OUTPUT_FILE]   (default: urdf/rv6sdl.urdf)
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_meshes as mm  # noqa: E402

DEG = math.pi / 180.0
# docs/robot.md, Mitsubishi RV-6SDL: d (m), theta offset (deg), a (m), alpha (deg), min, max (deg), speed (deg/s)
DH = [
    (0.350, 0.0, 0.085, -90.0, -170.0, 170.0, 250.0),
    (0.0, -90.0, 0.380, 0.0, -92.0, 135.0, 267.0),
    (0.0, -90.0, 0.100, -90.0, -129.0, 166.0, 267.0),
    (0.425, 0.0, 0.0, 90.0, -160.0, 160.0, 352.0),
    (0.0, 180.0, 0.0, 90.0, -120.0, 120.0, 450.0),
    (0.085, 0.0, 0.0, 0.0, -360.0, 360.0, 660.0),
]
# Joint torque limits for the simulator's servos, N m. Not from a datasheet (none is public): about 2-3x
# the static gravity torque with the 7 kg EPM assembly at full horizontal reach.
EFFORT = [400.0, 400.0, 200.0, 40.0, 40.0, 20.0]
ARM_MASS = 58.0  # kg, docs/robot.md; shared over the link solids by volume (uniform effective density)


# ----------------------------------------------------------------------------- small linear algebra
def matmul(A, B):
    return tuple(tuple(sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)) for i in range(3))


def transpose(A):
    return tuple(tuple(A[j][i] for j in range(3)) for i in range(3))


def rot_x(t):
    c, s = math.cos(t), math.sin(t)
    return ((1.0, 0.0, 0.0), (0.0, c, -s), (0.0, s, c))


def rot_y(t):
    c, s = math.cos(t), math.sin(t)
    return ((c, 0.0, s), (0.0, 1.0, 0.0), (-s, 0.0, c))


def rot_z(t):
    c, s = math.cos(t), math.sin(t)
    return ((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0))


def snap(R):
    # rotations by multiples of 90 deg: remove cos(pi/2) = 6e-17 so the rpy below is exact
    return tuple(tuple(float(round(x)) if abs(x - round(x)) < 1e-12 else x for x in row) for row in R)


def rpy_of(R):
    """URDF rpy (R = Rz(y) Ry(p) Rx(r)), also at gimbal lock (|p| = 90 deg, where r is set to 0)."""
    if abs(R[2][0]) < 1.0 - 1e-12:
        p = math.asin(-R[2][0])
        r = math.atan2(R[2][1], R[2][2])
        y = math.atan2(R[1][0], R[0][0])
    else:
        p = -math.copysign(math.pi / 2, R[2][0])
        r = 0.0
        y = math.atan2(-R[0][1], R[1][1])
    back = matmul(rot_z(y), matmul(rot_y(p), rot_x(r)))
    err = max(abs(back[i][j] - R[i][j]) for i in range(3) for j in range(3))
    assert err < 1e-15, (R, (r, p, y), err)
    return (r, p, y)


def fmt(x):
    x = 0.0 if x == 0.0 else x  # no "-0.0"
    return repr(x)


def vec(v):
    return ' '.join(fmt(x) for x in v)


# ----------------------------------------------------------------------------- inertia of solids
def solid_volume(solid):
    kind, dims, _, _ = solid
    if kind == 'cyl':
        return math.pi * dims[0] ** 2 * dims[1]
    return dims[0] * dims[1] * dims[2]


def solid_inertia_own(solid, mass):
    """Inertia about the solid's centre in its own frame, kg m^2 (diagonal)."""
    kind, dims, _, _ = solid
    if kind == 'cyl':
        r, h = dims
        ixx = mass * (3 * r * r + h * h) / 12.0
        return (ixx, ixx, mass * r * r / 2.0)
    sx, sy, sz = dims
    return (mass * (sy * sy + sz * sz) / 12.0, mass * (sx * sx + sz * sz) / 12.0,
            mass * (sx * sx + sy * sy) / 12.0)


def composite(solids_with_density):
    """Mass (kg), COM (m) and inertia about the COM in the link frame (kg m^2) of disjoint solids."""
    total = 0.0
    com = [0.0, 0.0, 0.0]
    parts = []
    for solid, rho in solids_with_density:
        m = rho * solid_volume(solid)
        total += m
        for i in range(3):
            com[i] += m * solid[3][i]
        parts.append((solid, m))
    com = [c / total for c in com]
    I = [[0.0] * 3 for _ in range(3)]
    for solid, m in parts:
        d = solid_inertia_own(solid, m)
        R = solid[2]
        Ic = matmul(matmul(R, tuple(tuple(d[i] if i == j else 0.0 for j in range(3))
                                     for i in range(3))), transpose(R))
        r = [solid[3][i] - com[i] for i in range(3)]
        rr = sum(x * x for x in r)
        for i in range(3):
            for j in range(3):
                I[i][j] += Ic[i][j] + m * ((rr if i == j else 0.0) - r[i] * r[j])  # parallel axis
    return total, com, I


# ----------------------------------------------------------------------------- URDF text
def link_xml(name, mass, com, I, mesh, comment):
    lines = ['  <!-- %s -->' % comment, '  <link name="%s">' % name]
    lines += ['    <inertial>',
              '      <origin xyz="%s" rpy="0 0 0"/>' % ' '.join('%.6g' % c for c in com),
              '      <mass value="%.6g"/>' % mass,
              '      <inertia ixx="%.6g" ixy="%.6g" ixz="%.6g" iyy="%.6g" iyz="%.6g" izz="%.6g"/>'
              % (I[0][0], _z(I[0][1]), _z(I[0][2]), I[1][1], _z(I[1][2]), I[2][2]),
              '    </inertial>']
    if mesh:
        for tag, path in (('visual', 'meshes/%s.obj' % mesh), ('collision', 'meshes/collision/%s.obj' % mesh)):
            lines += ['    <%s>' % tag, '      <origin xyz="0 0 0" rpy="0 0 0"/>',
                      '      <geometry><mesh filename="%s" scale="0.001 0.001 0.001"/></geometry>' % path]
            if tag == 'visual':
                lines.append('      <material name="%s"/>' % ('magnet' if name == 'epm' else 'arm'))
            lines.append('    </%s>' % tag)
    lines.append('  </link>')
    return lines


def _z(x):
    return 0.0 if abs(x) < 1e-12 else x


def joint_xml(name, kind, parent, child, xyz, rpy, limit=None, comment=None):
    lines = []
    if comment:
        lines.append('  <!-- %s -->' % comment)
    lines += ['  <joint name="%s" type="%s">' % (name, kind),
              '    <parent link="%s"/>' % parent, '    <child link="%s"/>' % child,
              '    <origin xyz="%s" rpy="%s"/>' % (vec(xyz), vec(rpy))]
    if kind == 'revolute':
        lower, upper, velocity, effort = limit
        lines += ['    <axis xyz="0 0 1"/>',
                  '    <limit lower="%s" upper="%s" velocity="%s" effort="%s"/>'
                  % (fmt(lower), fmt(upper), fmt(velocity), fmt(effort))]
    lines.append('  </joint>')
    return lines


def main(argv):
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out_path = argv[1] if len(argv) > 1 else os.path.join(repo, 'urdf', 'rv6sdl.urdf')

    arm_volume = sum(solid_volume(s)
                     for solids in mm.LINK_SOLIDS.values() for s in solids)
    rho = ARM_MASS / arm_volume  # kg/m^3, effective density of the arm's solids
    inertials = {name: composite([(s, rho) for s in solids]) for name, solids in mm.LINK_SOLIDS.items()}
    inertials['epm'] = composite(mm.epm_solids())

    x = ['<?xml version="1.0"?>',
         '<!-- Mitsubishi MELFA RV-6SDL holding the 4 in x 4 in EPM (CapSim).',
         '     Made by scripts/make_urdf.py from docs/robot.md: edit the script, not this file.',
         '     Kinematics: docs/robot.md\'s standard DH table regrouped exactly (see the script): joint i turns',
         '     about its own z after the fixed origin Tz(d_{i-1}) Tx(a_{i-1}) Rx(alpha_{i-1}) Rz(offset_i); the',
         '     DH theta offsets are in the zero pose. Limits in rad, velocity = maximum speed in rad/s.',
         '     Masses and inertias are an ASSUMPTION (no public data): each link is the solid cylinders and',
         '     boxes drawn in its mesh, of one uniform effective density %.1f kg/m^3 chosen so that the' % rho,
         '     arm (base to flange) weighs %.0f kg (docs/robot.md); inertias are those solids\' about their COM.' % ARM_MASS,
         '     EPM: NdFeB cylinder R 0.0508 m, L 0.1016 m, %.0f kg/m^3, on an aluminium (%.0f kg/m^3) adapter'
         % (mm.NDFEB_DENSITY, mm.ALUMINIUM_DENSITY),
         '     block. Frame epm = E: origin at the magnet centre, +z along the magnetization. The default',
         '     mount (joint epm_mount) puts the centre %.3f m out along the flange axis and Ez along the' % mm.EPM_OFFSET,
         '     flange x, perpendicular to the flange axis as in the paper; scenes override it (arm.epm_mount).',
         '     Meshes are in millimetres, declared by scale="0.001 0.001 0.001". -->',
         '<robot name="rv6sdl">',
         '  <material name="arm"><color rgba="0.85 0.85 0.82 1"/></material>',
         '  <material name="magnet"><color rgba="0.55 0.57 0.6 1"/></material>']
    names = ['base_link'] + ['link%d' % i for i in range(1, 7)]
    for i, name in enumerate(names):
        m, c, I = inertials[name]
        x += link_xml(name, m, c, I, name, 'fixed pedestal (arm base frame A)' if i == 0 else
                      'link %d: moves with joint%d' % (i, i))
    for i in range(6):
        d, off, a, alpha, lo, hi, speed = DH[i]
        if i == 0:
            xyz, R = (0.0, 0.0, 0.0), rot_z(off * DEG)
        else:
            dp, _, ap, alphap = DH[i - 1][:4]
            xyz, R = (ap, 0.0, dp), matmul(rot_x(alphap * DEG), rot_z(off * DEG))
        x += joint_xml('joint%d' % (i + 1), 'revolute', names[i], names[i + 1], xyz, rpy_of(snap(R)),
                       (lo * DEG, hi * DEG, speed * DEG, EFFORT[i]),
                       'J%d: d %g, theta offset %g deg, a %g, alpha %g deg; %g..%g deg, %g deg/s'
                       % (i + 1, d, off, a, alpha, lo, hi, speed))
    m, c, I = inertials['flange']
    x += link_xml('flange', m, c, I, 'flange', 'tool flange T: origin on the flange face, z = flange axis')
    d6, _, a6, alpha6 = DH[5][:4]
    x += joint_xml('flange', 'fixed', 'link6', 'flange', (a6, 0.0, d6), rpy_of(snap(rot_x(alpha6 * DEG))),
                   comment='Tz(d_6) Tx(a_6) Rx(alpha_6): DH frame 6')
    m, c, I = inertials['epm']
    x += link_xml('epm', m, c, I, 'epm', 'EPM magnet + adapter; frame E at the magnet centre, Ez = magnetization')
    x += joint_xml('epm_mount', 'fixed', 'flange', 'epm', (0.0, 0.0, mm.EPM_OFFSET),
                   rpy_of(snap(rot_y(90.0 * DEG))),
                   comment='default X_TE: Ez = Tx (perpendicular to the flange axis), centre %.3f m along Tz'
                   % mm.EPM_OFFSET)
    x.append('</robot>')
    with open(out_path, 'w', newline='\n') as f:
        f.write('\n'.join(x) + '\n')
    total = sum(inertials[n][0] for n in mm.LINK_SOLIDS)
    sys.stderr.write('arm %.3f kg (density %.1f kg/m^3), epm assembly %.3f kg\n'
                     % (total, rho, inertials['epm'][0]))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
