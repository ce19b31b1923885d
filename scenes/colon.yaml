# The colon phantom: the capsule driven along a lumen with four bends of 100 degrees at radii of
# 45 mm, pressed by the EPM against the lumen's upper wall while the side walls turn it round
# the bends, the tether trailing through the lumen behind it. The lumen (scenes/colon/lumen.obj, a
# 46 mm tube, 48 facets round) and the path along its centreline (scenes/colon/path.csv) are
# written by scripts/make_colon.py; edit the script, not its outputs. Same arm, magnets, capsule,
# tether material and loop as scenes/sine.yaml; the bounds below are measured (docs/results.md).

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
  # A flat-ended shell (cylinder, 2 mm rounded rims), not hemispherical ends: a 20 x 22 mm shell
  # with hemispheres is almost a ball that rolls and stands up under any pitch torque; this one
  # lies flat along its length (tests/sim/capsule_shell_test.cc).
  end_radius: 0.002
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
  links: 25                   # 20 mm links
  length: 0.5                 # from the floor outside the lumen to the capsule
  diameter: 0.006
  mass: 0.017                 # about 1200 kg/m^3 over the 6 mm section
  bending_stiffness: 1.0e-4   # EI, N m^2 (soft silicone tube with wires)
  torsional_stiffness: 6.7e-5 # GJ, N m^2 = EI / (1 + nu), nu ~ 0.5
  # N m^2 s: c = damping / l, c / k = 0.1 s per joint. Every trial runs stably at 1e-5 (the
  # articulated solve keeps its accuracy under stiff contact loads, tether/articulated_solve.cc),
  # with tracking figures within 0.1 mm of those at 1e-4.
  damping: 1.0e-5
  friction: 0.3
  anchor: {position: [-0.309629, 0.0, -0.017], rpy: [0.0, -0.074068, 0.0]}   # on the floor, straight to the capsule
  anchor_fixed: false
  mesh: ../urdf/meshes/tether_link.obj
  mesh_scale: [0.001, 0.001, 0.001]

floor:                        # top face at z = -0.020, under the lumen (its lowest point -0.010)
  name: floor
  pose: {position: [0.0, 0.0, -0.07]}
  size: [2.0, 2.0, 0.1]
  friction: 0.5

barriers:
  - name: lumen               # the inner wall: its top facet at z = 0.030, as the plates' underside
    shape: mesh
    mesh: colon/lumen.obj     # metres
    friction: 0.3

physics:
  dt: 0.002
  gravity: [0, 0, -9.81]
  contact: soft
  solver_iterations: 10

magnetics:
  model: exact-point

run:
  duration: 60.0              # s: 1 s hold + 53 s of path + 6 s to settle at the end
  seed: 1
  log_rate: 100
  trials: 2

control:                      # the paper's position + heading controller (scene/scene_section_control.cc)
  rate: 100                   # Hz: localization, filtering and control, as in the paper
  # model: absent, so it follows magnetics.model (--set magnetics.model=dipole switches both)
  k_p: 80                     # N/(m s): f_dot_des = k_p e_p
  k_o: 0.05                   # N m/s: tau_dot_des = k_o (h_c x h_des)
  task_weights: {force_rate_scale: 1.0, torque_rate_scale: 0.1, heading_priority: 4}
  damping: {lambda: 0.05, variable: true, epsilon: 1.0, lambda_max: 0.2}
  joint_limit_weighting: true
  joint_limit_margin: 0.01
  posture: {weights: [1, 1, 1, 1, 1, 1], k_null: 0.2}   # elbow up: q_des = arm.q0
  filter: {position_time_constant: 0.05, heading_time_constant: 0.05, velocity_time_constant: 0.1}
  feed_forward_gain: 1.0
  # Additions to the paper's loop (controller/control_loop.h), each measured on the sine
  # scene: the desired path's rates are fed forward instead of the noisy estimate's
  # (6 mm noise at 100 Hz makes the estimated velocity ~6x the path speed); the normal force is
  # held at its starting value (without it the EPM sinks 3 cm in 10 s and friction runs away); the
  # horizontal torque is held at zero (the capsule stays flat and in the EPM's mid-plane); the EPM
  # centre never goes below 9 cm (plate top 3.5 cm + EPM radius 5.08 cm: the arm has no colliders).
  feed_forward_source: desired
  normal_force: {gain: 1.0}   # 1/s; target absent: the force at the first control step
  torque_hold: {gain: 2.0}    # 1/s
  min_epm_height: 0.09        # m
  max_force: 6.0              # N: EPM motions may not raise |f| above it
  min_coupling_force: 0.05    # N: below it the coupling is lost
  max_coupling_distance: 0.25 # m
  failure_time: 1.0           # s a failing status may last before the run stops

trajectory:                   # the lumen's centreline from the capsule's start to 5 cm before the exit
  type: polyline
  waypoints_csv: colon/path.csv
  corner_blend: 0.002         # m: the 5 mm chords of the bends meet 7 deg apart
  speed: 0.01                 # m/s
  start_time: 1.0
  transient: 3.0

localization:
  mode: truth-noise           # the paper's simulation; --set localization.mode=sensors runs the
                              # simulated Hall triplets + IMU through the estimator instead
  noise: 0.006                # m per axis, the paper's 6 mm standard deviation (truth-noise)
  sensors:                    # scene/scene_section_localization.cc; figures chosen in its header
    method: dipole-inversion  # or field-map (the paper's map search; slower)
    map: {step: 0.002, extent: 0.3}
    hall:                     # TMAG5273A2-like 3-axis Hall: +-266 mT, 16-bit (8.1 uT LSB)
      triplets:               # either side of the capsule magnet, 12 mm apart along the heading
        - {position: [0.008, 0.0, 0.006], rpy: [0.0, 0.0, 0.0]}
        - {position: [-0.008, 0.0, -0.006], rpy: [0.0, 0.0, 3.141592653589793]}
      range: 0.266            # T per axis (the capsule magnet alone gives ~0.2 T there)
      noise: 1.0e-4           # T rms per axis per sample
      bias: 5.0e-5            # T per axis left after calibration, drawn once per run
      resolution: 8.1e-6      # T per LSB
      rate: 100               # Hz
    imu: {position: [0.0, 0.0, -0.008], rpy: [0.0, 0.0, 0.0], rate: 100,   # BMI160-like 6-axis IMU
          accel_noise: 0.0125, accel_bias: 0.05, gyro_noise: 8.7e-4, gyro_bias: 8.7e-3,
          gyro_bias_walk: 1.0e-4}
    estimator: {min_field: 5.0e-4, max_position_std: 0.005, max_yaw_std: 0.02,
                max_relative_residual: 0.02}
    filter: {k_p: 2.0, k_i: 0.05, heading_gain: 1.0, mid_plane_width: 0.2, accel_gate: 0.2}

# Bounds on summary.json (pooled over `capsim run --trials 4`): `capsim run` exits 1 naming each
# bound that fails. Keys: sim/closed_loop.h SummaryKeys(); each {min: , max: }.

expect:                       # measured: 2.49 / 5.38 mm, 0.036 / 0.156 rad, 1.08 mm (docs/results.md)
  lateral_deviation_mean_mm: {max: 3.5}
  lateral_deviation_max_mm: {max: 8.0}
  heading_error_mean_rad: {max: 0.06}
  heading_error_max_rad: {max: 0.3}
  path_end_distance_mm: {max: 5.0}     # it reaches the end of the path
  arm_contact_steps: {max: 0}          # the EPM and the arm touch nothing

render:                       # from in front and above the lumen, under the arm: the lumen's near
  camera: {position: [0.32, -0.20, 0.30], target: [0.32, 0.06, 0.0], fov_deg: 40}   # wall is cut away
