# Open loop: the EPM drags the capsule 20 cm along the barrier.
# The arm follows a script of EPM-centre waypoints (orientation held at its initial value):
# 1 s at rest over the capsule's start so that it settles against the plate, then 20 cm along +x
# at 2 cm/s, then 2 s of hold. The capsule should follow without penetrating the plate beyond 1 mm.
# It does, with a lag: pressed up by ~2.5 N, it slides only once the EPM is far enough ahead that the
# pull along the plate beats friction (0.3 x ~2.45 N); it first pitches toward the field (moving
# back ~5 mm in the first 2 s of the drag), then follows ~5 cm behind (5.0 cm on the soft contacts,
# 4.6-4.7 cm with `--set physics.contact=bullet`), and stays there in the hold (static friction).
# tests/sim/physics_drag_test.cc checks this for both contact models. `capsim run` simulates the
# 13 s in ~0.2 s wall on the soft contacts (50-70x real time; its first 2 s in bench/'s
# BM_DragRealTimeFactor: 62x), 23 s wall with Bullet's contact rows (at 1 ms).
# SI units; angles in rad.
#
# Shared geometry with line.yaml and sine.yaml (a test checks it): world z up; floor top at z = 0;
# barrier plate underside at z = 0.030 (5 mm thick); capsule (20 mm) centre at z = 0.020; EPM
# centre 0.100 m above it (z = 0.120), magnetization along -x; tether through two posts at x = 0.10.

arm:
  urdf: ../urdf/rv6sdl.urdf
  # Beside the workspace, facing it (+y): every point of the line and of the sine (amplitude
  # 5.5 cm) is reachable with the EPM above it, >= 0.73 rad from every joint limit, elbow up
  # (tests/scene/scene_loader_test.cc, ScenePathsAreReachableWithTheEpmAboveThem).
  base: {position: [0.4, -0.6, 0.0], rpy: [0.0, 0.0, 1.5707963267948966]}
  # EPM centre at (0.2, 0, 0.12), Ez = -x world, flange axis pointing down (IK of the URDF chain).
  q0: [0.321750554, 0.770547685, 1.897619224, 0.0, 0.473425745, 1.892546881]
  # the URDF's mount: EPM centre 0.085 m out along the flange axis, Ez perpendicular to it
  epm_mount: {position: [0.0, 0.0, 0.085], rpy: [0.0, 1.5707963267948966, 0.0]}
  joint_speed_limit: 0.5      # rad/s, a low speed override as in the lab (docs/robot.md)

epm:                          # N52, 4 in x 4 in, axial (docs/magnetics.md)
  radius: 0.0508
  length: 0.1016
  remanence: 1.48

capsule:
  radius: 0.010               # 20 mm diameter
  length: 0.022               # 22 mm including the rounded ends
  mass: 0.012                 # kg: the N52 magnet alone is 8.1 g (7500 kg/m^3), plus shell and electronics
  inertia: [0, 0, 0]          # solid capsule of that mass
  magnet_offset: [0, 0, 0]
  magnet: {radius: 0.00555625, length: 0.0111125, remanence: 1.48}   # K&J D77-N52
  friction: 0.3
  initial: {position: [0.2, 0.0, 0.020], rpy: [0.0, 1.5707963267948966, 0.0]}   # Cz = +x
  mesh: ../urdf/meshes/capsule.obj
  mesh_scale: [0.001, 0.001, 0.001]

tether:
  # Laid straight along +x from the root to the capsule's rear end (x = 0.189), passing between
  # the two posts at x = 0.10 (the paper's constraint). The root is free (anchor_fixed: false):
  # as in the paper, the tether slides through the constraint and is dragged along behind the
  # capsule; a clamp would pull taut after (length - 0.6 m) of travel and hold the capsule back.
  links: 30                   # 20 mm links
  length: 0.6                 # enough for 0.4 m of travel with the root still behind the posts
  diameter: 0.006
  mass: 0.020                 # about 1200 kg/m^3 over the 6 mm section
  bending_stiffness: 1.0e-4   # EI, N m^2 (soft silicone tube with wires)
  torsional_stiffness: 6.7e-5 # GJ, N m^2 = EI / (1 + nu), nu ~ 0.5
  damping: 1.0e-5             # N m^2 s: c = damping / l, c / k = 0.1 s per joint
  friction: 0.3
  anchor: {position: [-0.411, 0.0, 0.020], rpy: [0.0, 0.0, 0.0]}
  anchor_fixed: false
  mesh: ../urdf/meshes/tether_link.obj
  mesh_scale: [0.001, 0.001, 0.001]

floor:                        # top face at z = 0
  name: floor
  pose: {position: [0.0, 0.0, -0.05]}
  size: [2.0, 2.0, 0.1]
  friction: 0.5

barriers:
  - name: plate               # underside at z = 0.030, 5 mm thick, spanning the workspace
    pose: {position: [0.4, 0.0, 0.0325]}
    size: [0.8, 0.4, 0.005]
    friction: 0.3
  - name: post_left           # the tether constraint: a 10 mm gap between two posts at x = 0.10,
    pose: {position: [0.10, 0.010, 0.015]}   # floor to plate, so the tether cannot leave it
    size: [0.010, 0.010, 0.030]
    friction: 0.2
  - name: post_right
    pose: {position: [0.10, -0.010, 0.015]}
    size: [0.010, 0.010, 0.030]
    friction: 0.2

physics:
  # 2 ms, as the line and sine: the drag does not move with the step (final capsule x 0.3510 /
  # 0.3511 / 0.3510 m, mean lag 4.99 / 5.03 / 5.09 cm, peak plate force 2.62 / 2.62 / 2.61 N at
  # 1 / 2 / 4 ms; 4 ms with --set run.log_rate=50, a whole number of steps)
  dt: 0.002
  gravity: [0, 0, -9.81]
  # tether and capsule touch the floor, plate and posts through soft contacts solved with the
  # tether's springs (O(links)); `bullet` for Bullet's contact rows (solver_iterations apply to them)
  contact: soft
  solver_iterations: 50

magnetics:
  model: exact-point

run:
  duration: 13.0              # s: 1 s settle, 10 s drag, 2 s hold
  seed: 1
  log_rate: 100

script:
  waypoints:                  # EPM centre, m; linear in time between waypoints, held after the last
    - {t: 0.0, epm_position: [0.2, 0.0, 0.120]}
    - {t: 1.0, epm_position: [0.2, 0.0, 0.120]}
    - {t: 11.0, epm_position: [0.4, 0.0, 0.120]}
