#pragma once
// One experiment as plain data, loaded from a YAML scene file (scene/scene_loader.h). SI units:
// metres, kilograms, seconds, radians, tesla. Every field has a default a researcher expects; the
// loader rejects unknown keys, wrong types and out-of-range values naming file, line and key.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "controller/control_loop.h"
#include "magnetics/cylinder_magnet.h"
#include "magnetics/wrench.h"
#include "tether/tether_params.h"

namespace capsim::sim {

// A rigid pose as written in scenes: position (m) and roll-pitch-yaw (rad, X_WF = Rz(y) Ry(p) Rx(r)).
struct PoseSpec {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  Eigen::Isometry3d ToIsometry() const;
  static PoseSpec FromIsometry(const Eigen::Isometry3d& X);  // rpy in (-pi, pi], pitch in [-pi/2, pi/2]
};

struct ArmSpec {
  std::string urdf;                 // absolute path after loading (scene paths resolve to the file)
  PoseSpec base;                    // X_WA
  Eigen::VectorXd q0;               // initial joints, rad (size = URDF joints)
  PoseSpec epm_mount;               // X_TE: EPM centre on the flange; default (key absent): the URDF's EPM mount (Ez perpendicular to the flange axis)
  double joint_speed_limit = 0;     // rad/s applied to every joint if > 0 (else the URDF's limits)
  // arm.on_contact: a link or the EPM touching anything (floor, barriers, the tether or capsule
  // where they have colliders) stops the run (stop, the default) or is counted and reported in the
  // summary (report).
  bool stop_on_contact = true;
  // Optional tighter joint position limits [lower, upper] (rad), one per joint (empty: the URDF's),
  // e.g. to keep the elbow up as in the paper's Fig. 3. The loader checks lower < upper, that they
  // lie within the URDF's limits, and that q0 lies within them.
  std::vector<Eigen::Vector2d> joint_limits;
};

struct CapsuleSpec {
  double radius = 0.010;            // shell radius, m (20 mm diameter)
  double length = 0.022;            // shell length including rounded ends, m
  double end_radius = -1;           // rounding of the ends, m, (0, radius]; absent (< 0): radius (hemispheres)
  double mass = 0.005;              // kg
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();  // principal moments about the COM in C, kg m^2; zero: solid capsule
  Eigen::Vector3d magnet_offset = Eigen::Vector3d::Zero();  // p_CcmCm_C: magnet centre from COM, m
  magnetics::CylinderMagnet magnet = magnetics::kPaperCapsule;  // magnetized along Cz (the heading)
  double friction = 0.3;            // Coulomb coefficient against barriers and floor
  // Rolling and spinning resistance against barriers and floor, m: the contact resists rolling
  // (about the axes in the contact plane) and spinning (about the normal) with a torque of up to
  // this length times the normal force. A rigid cylinder on a rigid plate has none; on tissue or a
  // compliant shell the contact patch gives some (rolling resistance coefficient = this / radius).
  // Measured (tests/sim/capsule_rolling_test.cc): with none, the flat-ended shell (a cylinder)
  // pressed against a plate gains roll energy without input in Bullet's cylinder-box contact, from
  // a standing start to ~150 rad/s in 3 s; 1e-5 m (c_rr = 0.001, steel on steel) already holds it
  // still. Hence the default.
  // physics.contact bullet only (Bullet's torsional rows); the soft contacts roll freely, and a
  // scene that gives either key with soft contacts is rejected (rolling_resistance_given).
  double rolling_friction = 1e-5;
  double spinning_friction = 0;
  bool rolling_resistance_given = false;
  double contact_stiffness = 1e5;   // physics.contact soft: per shell contact point, N/m
  double contact_damping = 10;      // physics.contact soft: per shell contact point, N s/m
  PoseSpec initial;                 // X_WC at t = 0 (Cz = heading); key absent: resting on the default floor, (0, 0, radius), heading +x
  std::string mesh;                 // visual mesh (absolute path after loading); empty: a primitive
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();  // mesh units to m, per axis (as URDF scale)
};

struct TetherSpec {
  // the tether's physics (links, length, diameter, mass, EI, GJ, damping, friction), the tether
  // library's own struct: the world hands it to the builder as it is
  tether::TetherParams params;
  double contact_stiffness = 1e5;   // physics.contact soft: normal and tangential, N/m per metre of tether
  double contact_damping = 100;     // physics.contact soft: N s/m per metre of tether
  PoseSpec anchor;                  // pose of the tether root; the tether leaves along the anchor's +x;
                                    // key absent: laid straight behind the capsule (root = rear end - length * heading, +x = heading)
  bool anchor_fixed = true;         // true: root clamped at the anchor; false: free end (slides through barriers/posts)
  bool self_contact = true;         // soft contacts: the tether touches itself and the capsule
  std::string mesh;                 // visual mesh of one link (absolute path after loading); empty: a primitive
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();  // mesh units to m, per axis (as URDF scale)
};

// A static body: the floor or a barrier. Its frame B is `pose`; the shape is fixed in it:
//   box       centred on B, full extents `size` along Bx, By, Bz;
//   sphere    centred on B, `radius`;
//   cylinder  centred on B, axis Bz, `radius`, `length`;
//   plane     through B's origin, Bz its outward normal: the half-space below it is solid;
//   hull      the convex hull of `points` (m, in B), or of the vertices of `mesh`;
//   mesh      the triangles of `mesh` (a static, concave surface; OBJ, STL, PLY, ...).
// Mesh-file vertices are scaled by `mesh_scale` (m per file unit) before the pose is applied.
struct BarrierSpec {
  enum class Shape { kBox, kSphere, kCylinder, kPlane, kHull, kMesh };
  std::string name;
  Shape shape = Shape::kBox;
  PoseSpec pose;
  Eigen::Vector3d size = Eigen::Vector3d::Ones();  // box: full extents, m
  double radius = 0;                // sphere, cylinder: m
  double length = 0;                // cylinder: along Bz, m
  std::vector<Eigen::Vector3d> points;  // hull: vertices in B, m
  std::string mesh;                 // hull, mesh: the file (absolute after loading)
  double mesh_scale = 1;            // m per mesh-file unit
  double friction = 0.3;
};
const char* BarrierShapeName(BarrierSpec::Shape shape);
// The default floor: a box 2 m x 2 m x 0.1 m with its top face at z = 0, friction 0.3.
BarrierSpec DefaultFloor();

struct PhysicsSpec {
  double dt = 1e-3;                 // fixed step, s
  Eigen::Vector3d gravity{0, 0, -9.81};  // m/s^2
  int solver_iterations = 50;
  // How the tether links and the capsule touch the floor and barriers. soft (default): compliant
  // contacts solved with the implicit joint springs in one O(links) pass (tether/soft_contacts.h),
  // about 20-40x faster per step than the rows at 20-40 links. bullet: Bullet's multibody contact
  // rows, O(links^2) per step, kept for comparison (and for rolling resistance, which the soft
  // contacts do not model). Key `contact: soft | bullet`.
  bool soft_contact = true;
  // soft contacts: articulated solves per step for the stick/slide iteration (tether/soft_contacts.h).
  // 1: friction lagged by one step, no re-solve (the sine's lateral error within 0.3 % of 4 passes,
  // at 1 solve per step instead of 2.7). Key `friction_passes`, 1..kMaxFrictionPasses.
  static constexpr int kMaxFrictionPasses = 16;  // = tether::SoftContacts::kMaxPasses (world.cc checks)
  int friction_passes = 1;
};

struct MagneticsSpec {
  magnetics::WrenchModel model = magnetics::WrenchModel::kExactPoint;
  int exact_axial_nodes = 3;
  int exact_azimuthal_nodes = 8;
};

struct RunSpec {
  double duration = 10;             // simulated time, s
  std::uint64_t seed = 1;
  double log_rate = 100;            // rows per simulated second in log.csv, Hz
  int trials = 1;                   // closed loop: trials of `capsim run` (seeds seed..seed+trials-1); --trials overrides
};

// Open-loop motion of the arm (the drag scene, tests): either joint waypoints or EPM-centre
// waypoints (orientation held at its initial value, solved by damped least-squares IK), linearly
// interpolated in time and held after the last one. Empty: the arm holds q0.
struct ScriptWaypoint {
  double t = 0;                     // s, strictly increasing
  Eigen::VectorXd q;                // joint targets, rad (joint scripts)
  Eigen::Vector3d epm_position = Eigen::Vector3d::Zero();  // p_WEo, m (EPM scripts)
};
struct ScriptSpec {
  enum class Kind { kNone, kJoints, kEpm } kind = Kind::kNone;
  std::vector<ScriptWaypoint> waypoints;
};


// Closed loop: scene/scene_section_control.cc documents the keys.
struct ControlSpec {
  controller::ControlParams params;  // k_p, k_o > 0 required when a trajectory is given
  double failure_time = 1.0;         // s a failing status (joint-limit, weak-coupling, invalid-input) may persist before the run stops
};

// Desired path (scene/scene_section_trajectory.cc). kNone: no closed loop (the script, if any, runs).
struct TrajectorySpec {
  enum class Type { kNone, kLine, kSine, kPolyline } type = Type::kNone;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();       // m, W; key absent: the capsule magnet's initial position
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // horizontal (line, sine)
  double length = 0;                // m (line)
  double amplitude = 0;             // m (sine)
  double wavelength = 0;            // m (sine)
  double along_track_length = 0;    // m (sine)
  std::vector<Eigen::Vector3d> waypoints;  // m, W (polyline; inline or from waypoints_csv)
  std::string waypoints_csv;        // absolute path after loading, or empty
  double corner_blend = 0;          // m (polyline)
  double speed = 0;                 // m/s along the path, > 0
  double start_time = 0;            // s: the desired point holds at the start until then
  double transient = 0;             // s after start_time excluded from the metrics (start-up transient)
};

// Pose feedback. truth-noise: the true capsule magnet position plus Gaussian noise, true heading.
// The capsule electronics of the sensors mode (sim/capsule_sensors.h) and the estimator's
// parameters (controller/capsule_estimator.h); scene/scene_section_localization.cc documents keys.
struct HallTripletSpec {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // p_CH_C: from the capsule COM, m, C
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();       // triplet axes H in C, rad
};
struct HallSpec {
  // the two triplets: either side of the magnet, 12 mm apart along the heading (the second turned
  // by pi about Cz); the scenes' layout
  HallTripletSpec triplet[2] = {
      {Eigen::Vector3d(0.008, 0, 0.006), Eigen::Vector3d::Zero()},
      {Eigen::Vector3d(-0.008, 0, -0.006), Eigen::Vector3d(0, 0, 3.141592653589793)}};
  double range = 0.266;             // T per axis: readings clip here and flag saturation
  double noise = 1e-4;              // T, 1-sigma per axis per sample (white)
  double bias = 5e-5;               // T, 1-sigma per axis, drawn once per run (calibration residual)
  double resolution = 8.1e-6;       // T per LSB; 0: no quantization
  double rate = 100;                // Hz, sample rate
};
struct ImuSpec {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // p_CI_C, m
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();       // IMU axes I in C, rad
  double rate = 100;                // Hz
  double accel_noise = 0.0125;      // m/s^2, 1-sigma per axis per sample
  double accel_bias = 0.05;         // m/s^2, 1-sigma per axis, drawn once
  double gyro_noise = 8.7e-4;       // rad/s, 1-sigma per axis per sample
  double gyro_bias = 8.7e-3;        // rad/s, 1-sigma per axis, initial value drawn once
  double gyro_bias_walk = 1e-4;     // rad/s/sqrt(s): the bias's random-walk density
};
struct SensorsSpec {
  std::string method = "dipole-inversion";  // or "field-map"
  double map_step = 0.002;          // m, field-map grid step
  double map_extent = 0.3;          // m, field-map rho_max = z_max
  HallSpec hall;
  ImuSpec imu;
  // estimator
  double field_noise = -1;          // T assumed per axis; < 0: hall.noise
  double min_field = 5e-4;          // T
  double max_position_std = 0.005;  // m
  double max_yaw_std = 0.02;        // rad
  double max_relative_residual = 0.02;
  double k_p = 2.0;                 // filter, 1/s
  double k_i = 0.05;                // filter, 1/s^2
  double heading_gain = 1.0;
  double mid_plane_width = 0.2;
  double accel_gate = 0.2;
};

struct LocalizationSpec {
  std::string mode = "truth-noise";
  double noise = 0.006;             // position noise standard deviation per axis, m
  SensorsSpec sensors;              // mode sensors
};

// The friction coefficient of one pair of bodies (scene/scene_section_contacts.cc): "capsule",
// "tether", the floor's or a barrier's name. A pair not listed takes the smaller of the two
// bodies' coefficients (scene/pair_friction.h).
struct PairFrictionSpec {
  std::string a, b;                 // the bodies; at least one is the capsule or the tether
  double friction = 0;              // Coulomb coefficient of their contacts
  std::string where;                // "FILE:LINE:COL: contacts[i]" for messages
};

// Regression bounds on summary values (scene/scene_section_expect.cc).
struct ExpectBound {
  std::string key;                  // a summary key, e.g. lateral_deviation_mean_mm
  bool has_min = false, has_max = false;
  double min = 0, max = 0;
  std::string where;                // "FILE:LINE:COL: expect.KEY" for messages
};

// Off-screen rendering (scene/scene_section_render.cc documents the keys).
struct RenderSpec {
  enum class View { kOverview, kFollow } view = View::kOverview;
  bool has_camera = false;          // true: camera_position/target/fov_deg place the camera (view ignored)
  Eigen::Vector3d camera_position{0.8, -0.8, 0.6};  // m, W
  Eigen::Vector3d camera_target = Eigen::Vector3d::Zero();  // m, W
  double fov_deg = 45;              // vertical field of view, degrees
  double follow_distance = 0.35;    // m, eye to capsule (follow view)
  int width = 640;                  // pixels, even
  int height = 480;                 // pixels, even
  double fps = 30;                  // frames per simulated second
};

// Limits on what a scene may cost (the loader refuses more, docs/scenes.md): links (Bullet keeps a
// (3 links)^2 buffer per tether), the step, a trial's steps and its log rows.
constexpr int kMaxTetherLinks = 2000;
constexpr double kMinPhysicsDt = 1e-5;             // s
constexpr double kMaxStepsPerTrial = 1e9;          // about 11 h of a 30-link step
constexpr double kMaxLogRowsPerTrial = 1e7;        // about 10 GB of log.csv

struct Scene {
  std::string file;                 // the YAML it came from (absolute), for messages
  ArmSpec arm;
  magnetics::CylinderMagnet epm = magnetics::kPaperEpm;
  CapsuleSpec capsule;
  TetherSpec tether;
  // Static ground box; default: 2 m x 2 m x 0.1 m with its top face at z = 0.
  BarrierSpec floor = DefaultFloor();
  std::vector<BarrierSpec> barriers;  // static bodies of any shape
  std::vector<PairFrictionSpec> contacts;  // friction of listed pairs (others: the smaller)
  PhysicsSpec physics;
  MagneticsSpec magnetics;
  RunSpec run;
  ScriptSpec script;
  ControlSpec control;
  TrajectorySpec trajectory;
  LocalizationSpec localization;
  std::vector<ExpectBound> expect;
  RenderSpec render;
};

}  // namespace capsim::sim
