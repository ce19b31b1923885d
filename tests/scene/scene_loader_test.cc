// The scene loader: every scene in scenes/ loads and describes the shared geometry; defaults;
// --set overrides; and each kind of bad input gives one SceneError naming file, line, key and what
// was expected (messages matched by regex, as Drake does).
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "controller/kinematic_chain.h"
#include "scene/urdf_chain_loader.h"
#include "scene/scene_chain.h"
#include "scene/scene_loader.h"
#include "scene/scene_yaml.h"

namespace capsim::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::ContainsRegex;
using ::testing::HasSubstr;
using ::testing::Not;

constexpr double kPi = 3.14159265358979323846;

std::string SourcePath(const std::string& relative) {
  return std::string(CAPSIM_SOURCE_DIR) + "/" + relative;
}
std::string Urdf() { return SourcePath("urdf/rv6sdl.urdf"); }

// A folder of its own per test process (ctest may run tests in parallel).
std::string TempDir() {
  static const std::string dir = [] {
    const std::string d = ::testing::TempDir() + "capsim_scene_test_" + std::to_string(getpid());
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = TempDir() + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// Lines 1-3: the two required keys. Tests append sections from line 4 on, so line numbers in the
// expected messages can be read off the text.
std::string MinimalArm() {
  return "arm:\n  urdf: " + Urdf() + "\n  q0: [0.3, 0.7, 1.9, 0.0, 0.5, 1.9]\n";
}

// Loads `yaml` (written to a file) and returns the SceneError message, or "" if it loaded.
std::string LoadError(const std::string& yaml, const std::vector<std::string>& sets = {},
                      const std::string& name = "bad.yaml") {
  const std::string path = WriteFile(name, yaml);
  try {
    LoadScene(path, sets);
  } catch (const SceneError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << "not one line: " << message;
    return message;
  }
  return "";
}

// One regex fragment for "<file>:<line>:<col>: <key>: ".
std::string At(const std::string& file, int line, const std::string& key) {
  return file + ":" + std::to_string(line) + ":[0-9]+: " + key + ": ";
}

std::vector<std::string> SceneFiles() {
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(SourcePath("scenes"))) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// ---------------------------------------------------------------------------------------------
// The scenes in scenes/

TEST(SceneLoader, EverySceneInScenesLoads) {
  const std::vector<std::string> files = SceneFiles();
  ASSERT_GE(files.size(), 3u);  // line, sine, drag at least
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    EXPECT_NO_THROW({
      const Scene scene = LoadScene(file);
      EXPECT_EQ(scene.file, fs::path(file).lexically_normal().string());
      EXPECT_TRUE(fs::path(scene.arm.urdf).is_absolute());
      EXPECT_EQ(scene.arm.q0.size(), 6);
    });
  }
}

TEST(SceneLoader, PaperScenesReadWhatTheFilesSay) {
  const Scene line = LoadScene(SourcePath("scenes/line.yaml"));
  EXPECT_EQ(line.arm.urdf, fs::path(SourcePath("urdf/rv6sdl.urdf")).lexically_normal().string());
  EXPECT_EQ(line.tether.params.links, 30);
  EXPECT_DOUBLE_EQ(line.tether.params.length, 0.6);
  EXPECT_DOUBLE_EQ(line.tether.params.bending_stiffness, 1.0e-4);
  EXPECT_DOUBLE_EQ(line.tether.params.torsional_stiffness, 6.7e-5);
  EXPECT_FALSE(line.tether.anchor_fixed);
  EXPECT_DOUBLE_EQ(line.epm.radius, 0.0508);
  EXPECT_DOUBLE_EQ(line.epm.remanence, 1.48);
  EXPECT_DOUBLE_EQ(line.capsule.mass, 0.012);
  EXPECT_DOUBLE_EQ(line.physics.dt, 0.002);
  EXPECT_EQ(line.magnetics.model, magnetics::WrenchModel::kExactPoint);
  EXPECT_EQ(line.run.seed, 1u);
  ASSERT_EQ(line.barriers.size(), 3u);
  EXPECT_EQ(line.barriers[0].name, "plate");
  EXPECT_TRUE(fs::exists(line.capsule.mesh));
  EXPECT_EQ(line.script.kind, ScriptSpec::Kind::kNone);

  const Scene drag = LoadScene(SourcePath("scenes/drag.yaml"));
  ASSERT_EQ(drag.script.kind, ScriptSpec::Kind::kEpm);
  ASSERT_EQ(drag.script.waypoints.size(), 3u);
  // the drag covers 20 cm along the barrier, at the EPM's height
  const Eigen::Vector3d travel =
      drag.script.waypoints.back().epm_position - drag.script.waypoints.front().epm_position;
  EXPECT_NEAR(travel.x(), 0.20, 1e-12);
  EXPECT_NEAR(travel.tail<2>().norm(), 0, 1e-12);
}

// The physics helper and the controller rely on one geometry across the experiments.
TEST(SceneLoader, PaperScenesShareOneGeometry) {
  const Scene line = LoadScene(SourcePath("scenes/line.yaml"));
  for (const char* other : {"scenes/sine.yaml", "scenes/drag.yaml"}) {
    SCOPED_TRACE(other);
    const Scene s = LoadScene(SourcePath(other));
    EXPECT_EQ(s.arm.q0, line.arm.q0);
    EXPECT_EQ(s.arm.base.position, line.arm.base.position);
    EXPECT_EQ(s.arm.base.rpy, line.arm.base.rpy);
    EXPECT_EQ(s.arm.epm_mount.position, line.arm.epm_mount.position);
    EXPECT_EQ(s.arm.epm_mount.rpy, line.arm.epm_mount.rpy);
    EXPECT_EQ(s.capsule.initial.position, line.capsule.initial.position);
    EXPECT_EQ(s.capsule.initial.rpy, line.capsule.initial.rpy);
    EXPECT_EQ(s.tether.anchor.position, line.tether.anchor.position);
    EXPECT_EQ(s.tether.params.links, line.tether.params.links);
    EXPECT_EQ(s.tether.params.length, line.tether.params.length);
    EXPECT_EQ(s.floor.pose.position, line.floor.pose.position);
    EXPECT_EQ(s.floor.size, line.floor.size);
    ASSERT_EQ(s.barriers.size(), line.barriers.size());
    for (std::size_t i = 0; i < s.barriers.size(); ++i) {
      EXPECT_EQ(s.barriers[i].name, line.barriers[i].name);
      EXPECT_EQ(s.barriers[i].pose.position, line.barriers[i].pose.position);
      EXPECT_EQ(s.barriers[i].size, line.barriers[i].size);
    }
  }
  // and that geometry is the one agreed: floor top z = 0, plate underside z = 0.030, capsule
  // centre z = 0.020 touching it, horizontal
  const double floor_top = line.floor.pose.position.z() + 0.5 * line.floor.size.z();
  EXPECT_NEAR(floor_top, 0, 1e-12);
  const BarrierSpec& plate = line.barriers[0];
  EXPECT_NEAR(plate.pose.position.z() - 0.5 * plate.size.z(), 0.030, 1e-12);
  EXPECT_NEAR(plate.size.z(), 0.005, 1e-12);
  EXPECT_NEAR(line.capsule.initial.position.z(), 0.020, 1e-12);
  const Eigen::Vector3d heading = line.capsule.initial.ToIsometry().linear().col(2);
  EXPECT_NEAR(heading.z(), 0, 1e-12);
}

// FK of q0 through the URDF with the scene's base and mount: the EPM centre is over the capsule,
// 0.09-0.11 m above it, magnetized horizontally and antiparallel to the capsule's heading (the
// mid-plane field below an EPM points against its magnetization, so the capsule starts aligned).
// 1e-6 m: q0 is written with 9 decimals (1e-9 rad) times a ~1 m lever arm, far below 1e-6.
TEST(SceneLoader, PaperScenesStartWithTheEpmAboveTheCapsule) {
  for (const char* file : {"scenes/line.yaml", "scenes/sine.yaml", "scenes/drag.yaml"}) {
    SCOPED_TRACE(file);
    const Scene scene = LoadScene(SourcePath(file));
    const controller::KinematicChain chain = LoadSceneChain(scene);
    const Eigen::Isometry3d X_WE = controller::CalcEpmPose(chain, scene.arm.q0);
    const Eigen::Isometry3d X_WC = scene.capsule.initial.ToIsometry();
    const Eigen::Vector3d d = X_WE.translation() - X_WC.translation();
    EXPECT_NEAR(d.head<2>().norm(), 0, 1e-6);
    EXPECT_GE(d.z(), 0.09);
    EXPECT_LE(d.z(), 0.11);
    const Eigen::Vector3d ma = X_WE.linear().col(2);
    EXPECT_NEAR(ma.z(), 0, 1e-6);
    EXPECT_NEAR(ma.dot(X_WC.linear().col(2)), -1, 1e-9);
    // the EPM's lowest point (its axis is horizontal, so one radius down) clears the plate's top
    const BarrierSpec& plate = scene.barriers[0];
    EXPECT_GT(X_WE.translation().z() - scene.epm.radius,
              plate.pose.position.z() + 0.5 * plate.size.z() + 0.02);
  }
}

// Damped least-squares IK of the URDF chain, joint limits enforced by clamping each step.
bool SolveEpmPose(const controller::KinematicChain& chain, const Eigen::Vector3d& p_WE,
                  const Eigen::Matrix3d& R_WE, Eigen::VectorXd* q) {
  for (int it = 0; it < 100; ++it) {
    const Eigen::Isometry3d X = controller::CalcEpmPose(chain, *q);
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = p_WE - X.translation();
    const Eigen::AngleAxisd aa(R_WE * X.linear().transpose());
    e.tail<3>() = aa.angle() * aa.axis();
    if (e.norm() < 1e-11) return true;
    const Eigen::MatrixXd J = controller::CalcEpmJacobian(chain, *q);  // [v; omega]
    const Eigen::MatrixXd A = J * J.transpose() + 1e-8 * Eigen::MatrixXd::Identity(6, 6);
    *q += J.transpose() * A.ldlt().solve(e);
    for (int i = 0; i < chain.dof(); ++i) {
      (*q)[i] = std::clamp((*q)[i], chain.joints[i].lower, chain.joints[i].upper);
    }
  }
  return false;
}

// Every point of the paper's line and sine (x = 0.2..0.6 m, amplitude 5.5 cm, wavelength 20 cm)
// can have the EPM 0.1 m above it with the heading tangent, tracked continuously from q0, at
// least 0.5 rad from every joint limit (the chosen base gives >= 0.73 rad; joint 6 has +-2 pi).
TEST(SceneLoader, ScenePathsAreReachableWithTheEpmAboveThem) {
  const Scene scene = LoadScene(SourcePath("scenes/sine.yaml"));
  const controller::KinematicChain chain = LoadSceneChain(scene);
  const Eigen::Isometry3d X_WE0 = controller::CalcEpmPose(chain, scene.arm.q0);
  const double z = X_WE0.translation().z();
  const Eigen::Matrix3d R_WE0 = X_WE0.linear();
  for (double amplitude : {0.0, 0.055}) {
    SCOPED_TRACE(amplitude);
    Eigen::VectorXd q = scene.arm.q0;
    const double k = 2 * kPi / 0.2;
    double worst_margin = HUGE_VAL;
    for (int i = 0; i <= 400; ++i) {
      const double x = 0.2 + 0.001 * i;
      const double y = amplitude * std::sin(k * (x - 0.2));
      const double heading = std::atan(amplitude * k * std::cos(k * (x - 0.2)));
      const Eigen::Matrix3d R = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) * R_WE0;
      ASSERT_TRUE(SolveEpmPose(chain, Eigen::Vector3d(x, y, z), R, &q)) << "x = " << x;
      for (int j = 0; j < chain.dof(); ++j) {
        worst_margin = std::min({worst_margin, q[j] - chain.joints[j].lower,
                                 chain.joints[j].upper - q[j]});
      }
    }
    EXPECT_GE(worst_margin, 0.5);
  }
}

// ---------------------------------------------------------------------------------------------
// Defaults

TEST(SceneLoader, MissingKeysTakeTheDefaultsOfSceneH) {
  const Scene s = LoadScene(WriteFile("minimal.yaml", MinimalArm()));
  const Scene d;  // scene.h's defaults
  EXPECT_EQ(s.epm.radius, d.epm.radius);
  EXPECT_EQ(s.epm.length, d.epm.length);
  EXPECT_EQ(s.epm.remanence, d.epm.remanence);
  EXPECT_EQ(s.capsule.radius, d.capsule.radius);
  EXPECT_EQ(s.capsule.length, d.capsule.length);
  EXPECT_EQ(s.capsule.mass, d.capsule.mass);
  EXPECT_EQ(s.capsule.magnet.radius, d.capsule.magnet.radius);
  EXPECT_EQ(s.capsule.friction, d.capsule.friction);
  EXPECT_EQ(s.capsule.inertia, d.capsule.inertia);
  EXPECT_EQ(s.tether.params.links, d.tether.params.links);
  EXPECT_EQ(s.tether.params.length, d.tether.params.length);
  EXPECT_EQ(s.tether.params.bending_stiffness, d.tether.params.bending_stiffness);
  EXPECT_EQ(s.tether.params.torsional_stiffness, d.tether.params.torsional_stiffness);
  EXPECT_EQ(s.tether.params.damping, d.tether.params.damping);
  EXPECT_EQ(s.tether.anchor_fixed, d.tether.anchor_fixed);
  EXPECT_EQ(s.floor.size, d.floor.size);
  EXPECT_EQ(s.floor.pose.position, d.floor.pose.position);
  EXPECT_TRUE(s.barriers.empty());
  EXPECT_EQ(s.physics.dt, d.physics.dt);
  EXPECT_EQ(s.physics.gravity, d.physics.gravity);
  EXPECT_EQ(s.physics.solver_iterations, d.physics.solver_iterations);
  EXPECT_EQ(s.magnetics.model, d.magnetics.model);
  EXPECT_EQ(s.run.duration, d.run.duration);
  EXPECT_EQ(s.run.seed, d.run.seed);
  EXPECT_EQ(s.run.log_rate, d.run.log_rate);
  EXPECT_EQ(s.script.kind, ScriptSpec::Kind::kNone);
  EXPECT_EQ(s.arm.joint_speed_limit, 0);
  EXPECT_TRUE(s.capsule.mesh.empty());
}

TEST(SceneLoader, DerivedDefaultsFollowTheUrdfAndTheCapsule) {
  const Scene s = LoadScene(WriteFile("minimal.yaml", MinimalArm()));
  const controller::KinematicChain urdf = LoadSceneChain(s);
  // epm_mount: the URDF's own (Ez perpendicular to the flange axis), round-tripped through rpy
  EXPECT_TRUE(s.arm.epm_mount.ToIsometry().isApprox(LoadUrdfArm(Urdf()).chain.X_TE, 1e-12));
  // joint limits: the URDF's
  ASSERT_EQ(s.arm.joint_limits.size(), 6u);
  EXPECT_EQ(s.arm.joint_limits[1][0], urdf.joints[1].lower);
  // the capsule rests on the floor (top z = 0), heading +x; the tether lies straight behind it
  EXPECT_NEAR(s.capsule.initial.position.z(), s.capsule.radius, 1e-15);
  const Eigen::Isometry3d X_WC = s.capsule.initial.ToIsometry();
  EXPECT_TRUE(X_WC.linear().col(2).isApprox(Eigen::Vector3d::UnitX(), 1e-15));
  const Eigen::Vector3d rear = X_WC * Eigen::Vector3d(0, 0, -0.5 * s.capsule.length);
  const Eigen::Isometry3d X_WK = s.tether.anchor.ToIsometry();
  EXPECT_NEAR((X_WK * Eigen::Vector3d(s.tether.params.length, 0, 0) - rear).norm(), 0, 1e-15);
}


// ---------------------------------------------------------------------------------------------
// Poses and helpers

// URDF convention X = Rz(yaw) Ry(pitch) Rx(roll): yaw pi/2 maps x to y, pitch pi/2 maps z to x.
TEST(ScenePose, RpyFollowsTheUrdfConvention) {
  PoseSpec yaw{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0, 0, kPi / 2)};
  EXPECT_TRUE((yaw.ToIsometry().linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-15));
  EXPECT_TRUE((yaw.ToIsometry() * Eigen::Vector3d::Zero()).isApprox(Eigen::Vector3d(1, 2, 3)));
  PoseSpec pitch{Eigen::Vector3d::Zero(), Eigen::Vector3d(0, kPi / 2, 0)};
  EXPECT_TRUE((pitch.ToIsometry().linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX(), 1e-15));
  // the composition order: roll first, then pitch, then yaw (about fixed axes)
  PoseSpec all{Eigen::Vector3d::Zero(), Eigen::Vector3d(0.3, -0.4, 1.1)};
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())).toRotationMatrix();
  EXPECT_TRUE(all.ToIsometry().linear().isApprox(R, 1e-15));
}

// Round trip over curated angles including the gimbal-lock corners (pitch = +-pi/2), where rpy is
// not unique: compare the isometries. 1e-12: a few roundings of atan2/sin/cos of O(1) values.
TEST(ScenePose, IsometryRoundTripsThroughRpyIncludingGimbalLock) {
  const std::vector<double> angles = {0, 0.1, -0.7, kPi / 2, -kPi / 2, 3.0, -3.0, kPi};
  for (double r : angles) {
    for (double p : angles) {
      for (double y : angles) {
        const PoseSpec pose{Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector3d(r, p, y)};
        const Eigen::Isometry3d X = pose.ToIsometry();
        const PoseSpec back = PoseSpec::FromIsometry(X);
        EXPECT_TRUE(back.ToIsometry().isApprox(X, 1e-12)) << r << " " << p << " " << y;
        EXPECT_LE(std::abs(back.rpy.y()), kPi / 2 + 1e-12);
      }
    }
  }
}

TEST(SceneYaml, NearestKeySuggestsCloseTyposOnly) {
  const std::vector<std::string> keys = {"links", "length", "bending_stiffness", "damping"};
  EXPECT_EQ(scene_yaml::NearestKey("linkz", keys), "links");
  EXPECT_EQ(scene_yaml::NearestKey("Lenght", keys), "length");
  EXPECT_EQ(scene_yaml::NearestKey("bending_stifness", keys), "bending_stiffness");
  EXPECT_EQ(scene_yaml::NearestKey("colour", keys), "");
}

// ---------------------------------------------------------------------------------------------
// Overrides

TEST(SceneOverride, SetsScalarsListsAndNewSections) {
  const std::string path = SourcePath("scenes/line.yaml");
  const Scene s = LoadScene(path, {"tether.links=12", "capsule.initial.position=[0.19, 0.01, 0.02]",
                                   "magnetics.model=dipole", "run.seed=7", "barriers[1].friction=0.45",
                                   "barriers.2.friction=0.55", "tether.anchor_fixed=true"});
  EXPECT_EQ(s.tether.params.links, 12);
  EXPECT_EQ(s.capsule.initial.position, Eigen::Vector3d(0.19, 0.01, 0.02));
  EXPECT_EQ(s.magnetics.model, magnetics::WrenchModel::kDipole);
  EXPECT_EQ(s.run.seed, 7u);
  EXPECT_DOUBLE_EQ(s.barriers[1].friction, 0.45);
  EXPECT_DOUBLE_EQ(s.barriers[2].friction, 0.55);
  EXPECT_TRUE(s.tether.anchor_fixed);
  // everything else is untouched
  const Scene plain = LoadScene(path);
  EXPECT_EQ(s.tether.params.length, plain.tether.params.length);
  EXPECT_EQ(s.barriers[0].friction, plain.barriers[0].friction);
}

TEST(SceneOverride, CreatesMissingSectionsAndAppendsListElements) {
  const Scene s = LoadScene(WriteFile("minimal.yaml", MinimalArm()),
                            {"physics.dt=0.0005", "barriers[0]={name: wall, size: [0.1, 0.1, 0.1], "
                                                  "pose: {position: [1, 0, 0.05]}}",
                             "barriers[1].size=[0.2, 0.2, 0.2]", "barriers[1].pose.position=[-1, 0, 0.1]"});
  EXPECT_EQ(s.physics.dt, 0.0005);
  ASSERT_EQ(s.barriers.size(), 2u);
  EXPECT_EQ(s.barriers[0].name, "wall");
  EXPECT_EQ(s.barriers[1].name, "barrier1");  // default name
  EXPECT_EQ(s.barriers[1].size, Eigen::Vector3d(0.2, 0.2, 0.2));
}

TEST(SceneOverride, LaterOverrideWins) {
  const Scene s = LoadScene(SourcePath("scenes/line.yaml"), {"tether.links=12", "tether.links=14"});
  EXPECT_EQ(s.tether.params.links, 14);
}

TEST(SceneOverride, RejectsUnknownKeyNamingItAndTheNearestKnownOne) {
  const std::string file = SourcePath("scenes/line.yaml");
  try {
    LoadScene(file, {"tether.linkz=3"});
    FAIL() << "accepted an unknown key";
  } catch (const SceneError& e) {
    EXPECT_THAT(e.what(), ContainsRegex("line\\.yaml: --set tether\\.linkz=3: tether\\.linkz: "
                                        "unknown key \\(did you mean 'tether\\.links'\\?\\)"));
  }
  EXPECT_THAT(LoadError(MinimalArm(), {"contrl.rate=100"}),
              ContainsRegex("--set contrl\\.rate=100: contrl: unknown section"));
}

TEST(SceneOverride, ValidatesOverriddenValuesLikeFileValues) {
  EXPECT_THAT(LoadError(MinimalArm(), {"tether.links=0"}),
              ContainsRegex("bad\\.yaml: --set tether\\.links=0: tether\\.links: expected an integer in "
                            "\\[1, 2000\\], got 0"));
  EXPECT_THAT(LoadError(MinimalArm(), {"capsule.initial.position=[1, 2]"}),
              ContainsRegex("capsule\\.initial\\.position: expected a list of 3 numbers, got 2"));
  EXPECT_THAT(LoadError(MinimalArm(), {"physics.dt=-1e-3"}),
              ContainsRegex("--set physics\\.dt=-1e-3: physics\\.dt: expected a finite number in \\[1e-05, 0\\.01\\]"));
}

// The control and logging loops count physics steps, and the capsule's sensors are sampled after
// steps: a rate between whole step counts would run at another rate (100 Hz at dt = 4 ms ran the
// controller at 83 Hz, silently) or jitter by a step.
TEST(SceneLoader, RejectsRatesThatAreNotAWholeNumberOfSteps) {
  EXPECT_THAT(LoadError(MinimalArm(), {"physics.dt=0.004"}),
              ContainsRegex("run\\.log_rate: expected a rate whose period is a whole number of physics "
                            "steps \\(physics\\.dt = 0\\.004 s\\), got 100 Hz \\(the default; set run\\.log_rate\\)"));
  EXPECT_THAT(LoadError(MinimalArm(), {"physics.dt=0.004", "run.log_rate=50", "control.rate=100"}),
              ContainsRegex("control\\.rate: expected a rate whose period is a whole number of physics steps"));
  const std::string sine = SourcePath("scenes/sine.yaml");
  EXPECT_NO_THROW(LoadScene(sine, {"physics.dt=0.004", "run.log_rate=50", "control.rate=250",
                                   "localization.sensors.hall.rate=125", "localization.sensors.imu.rate=250"}));
  EXPECT_NO_THROW(LoadScene(sine, {"physics.dt=0.002"}));
  EXPECT_NO_THROW(LoadScene(sine, {"physics.dt=0.0002"}));
  EXPECT_NO_THROW(LoadScene(sine, {"physics.dt=0.000333333333333333"}));  // 1/3 ms to 15 digits
  EXPECT_THAT(LoadError(MinimalArm(), {"physics.dt=0.001", "run.log_rate=300"}),
              ContainsRegex("run\\.log_rate: .* got 300 Hz"));
  // the capsule's sensors are sampled after physics steps too
  auto sine_error = [&](const std::string& set) -> std::string {
    try {
      LoadScene(sine, {set});
    } catch (const SceneError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_THAT(sine_error("localization.sensors.hall.rate=300"),
              ContainsRegex("localization\\.sensors\\.hall\\.rate: expected a rate whose period is a whole number"));
  EXPECT_THAT(sine_error("localization.sensors.imu.rate=300"),
              ContainsRegex("localization\\.sensors\\.imu\\.rate: expected a rate whose period is a whole number"));
  EXPECT_EQ(sine_error("localization.sensors.imu.rate=250"), "");
}

// friction_passes belongs to the soft contacts; with Bullet's rows it would be ignored.
TEST(SceneLoader, RejectsFrictionPassesWithBulletContacts) {
  const std::string sine = SourcePath("scenes/sine.yaml");
  EXPECT_NO_THROW(LoadScene(sine, {"physics.friction_passes=4"}));
  EXPECT_THAT(LoadError(MinimalArm(), {"physics.contact=bullet", "physics.friction_passes=2"}),
              ContainsRegex("physics\\.friction_passes: expected only with contact: soft"));
  EXPECT_THAT(LoadError(MinimalArm(), {"physics.contact=soft", "physics.friction_passes=17"}),
              ContainsRegex("physics\\.friction_passes: expected an integer in \\[1, 16\\], got 17"));
}

TEST(SceneOverride, RejectsMalformedAssignments) {
  EXPECT_THAT(LoadError(MinimalArm(), {"tether.links"}),
              ContainsRegex("bad\\.yaml: --set tether\\.links: expected key\\.path=value"));
  EXPECT_THAT(LoadError(MinimalArm(), {"tether..links=3"}), ContainsRegex("expected a key path"));
  EXPECT_THAT(LoadError(MinimalArm(), {"tether.links=[1, 2"}),
              ContainsRegex("--set tether\\.links=\\[1, 2: the value is not valid YAML"));
  EXPECT_THAT(LoadError(MinimalArm(), {"barriers[3].size=[1, 1, 1]"}),
              ContainsRegex("barriers\\[3\\]: index past the end of barriers"));
  EXPECT_THAT(LoadError(MinimalArm(), {"arm.urdf.x=1"}),
              ContainsRegex("arm\\.urdf is not a map, so it has no key 'x'"));
}

// ApplyOverride is public for sweeps: it edits a tree in place and reports what it created.
TEST(SceneOverride, ApplyOverrideEditsTheTreeInPlace) {
  YAML::Node root = YAML::Load("tether: {links: 3}\nbarriers: [{name: a}]\n");
  const AppliedOverride a = ApplyOverride(&root, "tether.links=[1, 2]", "x.yaml");
  EXPECT_EQ(a.key_path, "tether.links");
  EXPECT_TRUE(a.created.empty());
  ASSERT_TRUE(root["tether"]["links"].IsSequence());
  EXPECT_EQ(root["tether"]["links"][1].as<int>(), 2);
  const AppliedOverride b = ApplyOverride(&root, "run.seed=5", "x.yaml");
  EXPECT_EQ(b.created, (std::vector<std::string>{"run", "run.seed"}));
  EXPECT_EQ(root["run"]["seed"].as<int>(), 5);
  const AppliedOverride c = ApplyOverride(&root, "barriers.0.name=b", "x.yaml");
  EXPECT_EQ(c.key_path, "barriers[0].name");
  EXPECT_EQ(root["barriers"][0]["name"].as<std::string>(), "b");
  EXPECT_EQ(root["barriers"].size(), 1u);
}

// ---------------------------------------------------------------------------------------------
// Bad input: one line naming file, line, key and what was expected

TEST(SceneBadInput, MalformedYamlNamesFileAndLine) {
  const std::string msg = LoadError(MinimalArm() + "tether:\n  links: [1, 2\n  length: 3\n");
  EXPECT_THAT(msg, ContainsRegex("bad\\.yaml:[56]:[0-9]+: malformed YAML: "));
}

TEST(SceneBadInput, UnknownKeyNamesLineAndSuggestsTheNearestKey) {
  const std::string msg = LoadError(MinimalArm() + "tether:\n  links: 10\n  lenght: 0.5\n");
  EXPECT_THAT(msg, ContainsRegex(At("bad\\.yaml", 6, "tether\\.lenght") +
                                 "unknown key \\(did you mean 'tether\\.length'\\?\\)"));
  // a key far from every known one lists them instead
  EXPECT_THAT(LoadError(MinimalArm() + "physics:\n  color: red\n"),
              ContainsRegex(At("bad\\.yaml", 5, "physics\\.color") +
                            "unknown key \\(expected one of: dt, gravity, solver_iterations, contact, friction_passes\\)"));
  // nested maps too
  EXPECT_THAT(LoadError(MinimalArm() + "capsule:\n  magnet: {radius: 0.005, remanance: 1.4}\n"),
              ContainsRegex(At("bad\\.yaml", 5, "capsule\\.magnet\\.remanance") +
                            "unknown key \\(did you mean 'capsule\\.magnet\\.remanence'\\?\\)"));
}

TEST(SceneBadInput, UnknownSectionIsRejected) {
  EXPECT_THAT(LoadError(MinimalArm() + "tehter:\n  links: 3\n"),
              ContainsRegex(At("bad\\.yaml", 4, "tehter") +
                            "unknown section \\(did you mean 'tether'\\?\\)"));
}

TEST(SceneBadInput, DuplicateKeyIsRejected) {
  EXPECT_THAT(LoadError(MinimalArm() + "run:\n  seed: 1\n  seed: 2\n"),
              ContainsRegex(At("bad\\.yaml", 6, "run\\.seed") + "duplicate key \\(first given at line 5\\)"));
}

TEST(SceneBadInput, WrongTypesNameWhatWasExpected) {
  EXPECT_THAT(LoadError(MinimalArm() + "tether:\n  links: ten\n"),
              ContainsRegex(At("bad\\.yaml", 5, "tether\\.links") +
                            "expected an integer in \\[1, 2000\\], got 'ten'"));
  EXPECT_THAT(LoadError(MinimalArm() + "tether:\n  links: 2.5\n"),
              ContainsRegex(At("bad\\.yaml", 5, "tether\\.links") + "expected an integer"));
  EXPECT_THAT(LoadError(MinimalArm() + "capsule:\n  mass: [1]\n"),
              ContainsRegex(At("bad\\.yaml", 5, "capsule\\.mass") +
                            "expected a finite number in \\(0, 100\\], got a list"));
  EXPECT_THAT(LoadError(MinimalArm() + "capsule:\n  mass: \"0.01\"\n"),
              ContainsRegex(At("bad\\.yaml", 5, "capsule\\.mass") + "expected .*got the string \"0\\.01\""));
  EXPECT_THAT(LoadError(MinimalArm() + "tether:\n  anchor_fixed: maybe\n"),
              ContainsRegex(At("bad\\.yaml", 5, "tether\\.anchor_fixed") + "expected true or false"));
  EXPECT_THAT(LoadError(MinimalArm() + "tether: 3\n"),
              ContainsRegex(At("bad\\.yaml", 4, "tether") + "expected a map of keys, got '3'"));
  EXPECT_THAT(LoadError(MinimalArm() + "magnetics:\n  model: dipol\n"),
              ContainsRegex(At("bad\\.yaml", 5, "magnetics\\.model") +
                            "expected dipole, exact-point or exact, got 'dipol'"));
  EXPECT_THAT(LoadError(MinimalArm() + "run:\n  seed: -1\n"),
              ContainsRegex(At("bad\\.yaml", 5, "run\\.seed") + "expected an integer in \\[0, "));
  EXPECT_THAT(LoadError(MinimalArm() + "barriers:\n  name: plate\n"),
              ContainsRegex(At("bad\\.yaml", 5, "barriers") + "expected a list of barriers"));
  EXPECT_THAT(LoadError("- 1\n- 2\n"), ContainsRegex("bad\\.yaml:1:1: expected a map of sections"));
}

// What a run may cost is bounded (scene/scene.h's limits): links, the step, a trial's steps and its
// log rows, each refused naming the key and the way out.
TEST(SceneBadInput, RunsPastTheCostLimitsAreRefused) {
  EXPECT_THAT(LoadError(MinimalArm() + "tether:\n  links: 2001\n"),
              ContainsRegex(At("bad\\.yaml", 5, "tether\\.links") + "expected an integer in \\[1, 2000\\]"));
  EXPECT_THAT(LoadError(MinimalArm() + "physics:\n  dt: 1e-6\n"),
              ContainsRegex(At("bad\\.yaml", 5, "physics\\.dt") + "expected a finite number in \\[1e-05, 0\\.01\\]"));
  EXPECT_THAT(LoadError(MinimalArm() + "physics:\n  dt: 1e-5\nrun:\n  duration: 20000\n  log_rate: 100\n"),
              ContainsRegex("run\\.duration: expected at most 1000000000 physics steps per trial .*shorten the run"));
  EXPECT_THAT(LoadError(MinimalArm() + "run:\n  duration: 200000\n  log_rate: 100\n"),
              ContainsRegex("run\\.log_rate: expected at most 10000000 log rows per trial .*lower run\\.log_rate"));
}

TEST(SceneBadInput, OutOfRangeValuesAreRejected) {
  EXPECT_THAT(LoadError(MinimalArm() + "capsule:\n  mass: -0.01\n"),
              ContainsRegex(At("bad\\.yaml", 5, "capsule\\.mass") +
                            "expected a finite number in \\(0, 100\\], got -0\\.01"));
  EXPECT_THAT(LoadError(MinimalArm() + "tether:\n  mass: 0\n"),
              ContainsRegex(At("bad\\.yaml", 5, "tether\\.mass") + "expected a finite number in \\(0, 100\\], got 0"));
  EXPECT_THAT(LoadError(MinimalArm() + "tether:\n  links: 0\n"),
              ContainsRegex(At("bad\\.yaml", 5, "tether\\.links") + "expected an integer in \\[1, 2000\\], got 0"));
  EXPECT_THAT(LoadError(MinimalArm() + "tether:\n  bending_stiffness: -1e-4\n"),
              ContainsRegex(At("bad\\.yaml", 5, "tether\\.bending_stiffness") + "expected a finite number > 0"));
  EXPECT_THAT(LoadError(MinimalArm() + "physics:\n  dt: 0\n"),
              ContainsRegex(At("bad\\.yaml", 5, "physics\\.dt") + "expected a finite number in \\[1e-05, 0\\.01\\], got 0"));
  EXPECT_THAT(LoadError(MinimalArm() + "epm:\n  remanence: 14800\n"),
              ContainsRegex(At("bad\\.yaml", 5, "epm\\.remanence") + "expected a finite number in \\(0, 2\\]"));
  EXPECT_THAT(LoadError(MinimalArm() + "barriers:\n  - {name: p, size: [1, 0, 1]}\n"),
              ContainsRegex(At("bad\\.yaml", 5, "barriers\\[0\\]\\.size\\[1\\]") + "expected a finite number in \\(0, 100\\]"));
  EXPECT_THAT(LoadError(MinimalArm() + "physics:\n  contact: rigid\n"),
              ContainsRegex(At("bad\\.yaml", 5, "physics\\.contact") + "expected soft or bullet, got 'rigid'"));
  EXPECT_THAT(LoadError(MinimalArm() + "tether:\n  contact_stiffness: 0\n"),
              ContainsRegex(At("bad\\.yaml", 5, "tether\\.contact_stiffness") + "expected"));
  EXPECT_THAT(LoadError(MinimalArm() + "capsule:\n  contact_damping: -1\n"),
              ContainsRegex(At("bad\\.yaml", 5, "capsule\\.contact_damping") + "expected"));
  EXPECT_THAT(LoadError(MinimalArm() + "capsule:\n  rolling_friction: -1e-4\n"),
              ContainsRegex(At("bad\\.yaml", 5, "capsule\\.rolling_friction") + "expected a finite number in \\[0, 0\\.01\\]"));
  EXPECT_THAT(LoadError(MinimalArm() + "capsule:\n  spinning_friction: 0.5\n"),
              ContainsRegex(At("bad\\.yaml", 5, "capsule\\.spinning_friction") + "expected a finite number in \\[0, 0\\.01\\]"));
  EXPECT_THAT(LoadError(MinimalArm() + "capsule:\n  length: 0.015\n"),
              ContainsRegex(At("bad\\.yaml", 5, "capsule\\.length") + "expected at least the diameter"));
  EXPECT_THAT(LoadError(MinimalArm() + "capsule:\n  inertia: [1e-6, 1e-6, 5e-6]\n"),
              ContainsRegex(At("bad\\.yaml", 5, "capsule\\.inertia") + ".*each <= the sum of the other two"));
  EXPECT_THAT(LoadError(MinimalArm() + "capsule:\n  magnet: {radius: 0.02}\n"),
              ContainsRegex(At("bad\\.yaml", 5, "capsule\\.magnet") + "the capsule magnet .*does not fit inside the shell"));
  EXPECT_THAT(LoadError(MinimalArm() + "run:\n  duration: 1e-4\n"),
              ContainsRegex(At("bad\\.yaml", 5, "run\\.duration") + "expected at least one physics step"));
  EXPECT_THAT(LoadError(MinimalArm() + "barriers:\n  - {name: floor}\n"),
              ContainsRegex(At("bad\\.yaml", 5, "barriers\\[0\\]\\.name") + "expected a unique name"));
}

TEST(SceneBadInput, NonFiniteNumbersAreRejected) {
  EXPECT_THAT(LoadError(MinimalArm() + "tether:\n  length: .nan\n"),
              ContainsRegex(At("bad\\.yaml", 5, "tether\\.length") + "expected a finite number .*got \\.nan"));
  EXPECT_THAT(LoadError(MinimalArm() + "physics:\n  gravity: [0, 0, -.inf]\n"),
              ContainsRegex(At("bad\\.yaml", 5, "physics\\.gravity\\[2\\]") + "expected a finite number"));
  EXPECT_THAT(LoadError(MinimalArm() + "capsule:\n  initial: {position: [.inf, 0, 0.01]}\n"),
              ContainsRegex(At("bad\\.yaml", 5, "capsule\\.initial\\.position\\[0\\]") + "expected a finite number, got \\.inf"));
}

TEST(SceneBadInput, JointLimitWithLowerAboveUpperIsRejected) {
  const std::string yaml = MinimalArm() +
                           "  joint_limits: [[-1, 1], [0.5, -0.5], [-1, 2], [-1, 1], [-1, 1], [-3, 3]]\n";
  EXPECT_THAT(LoadError(yaml), ContainsRegex(At("bad\\.yaml", 4, "arm\\.joint_limits\\[1\\]") +
                                             "expected lower < upper, got \\[0\\.5, -0\\.5\\]"));
  // limits can only tighten the URDF's, and q0 must lie within them
  EXPECT_THAT(LoadError(MinimalArm() + "  joint_limits: [[-4, 1], [0, 1], [-1, 2], [-1, 1], [-1, 1], [-3, 3]]\n"),
              ContainsRegex("arm\\.joint_limits\\[0\\]: expected limits within the URDF's"));
  EXPECT_THAT(LoadError(MinimalArm() + "  joint_limits: [[-1, 1], [0.0, 0.6], [-1, 2], [-1, 1], [-1, 1], [-3, 3]]\n"),
              ContainsRegex(At("bad\\.yaml", 3, "arm\\.q0\\[1\\]") + "expected an angle within the joint limits \\[0, 0\\.6\\]"));
}

TEST(SceneBadInput, RequiredArmKeysMustBeGiven) {
  EXPECT_THAT(LoadError("arm:\n  q0: [0, 0, 0, 0, 0, 0]\n"),
              ContainsRegex("bad\\.yaml:2:[0-9]+: arm\\.urdf: required key missing"));
  EXPECT_THAT(LoadError("arm:\n  urdf: " + Urdf() + "\n"),
              ContainsRegex("arm\\.q0: required key missing: expected the initial joint angles"));
  EXPECT_THAT(LoadError(""), ContainsRegex("bad\\.yaml: arm\\.urdf: required key missing"));
}

TEST(SceneBadInput, MissingUrdfNamesTheResolvedPath) {
  const std::string msg = LoadError("arm:\n  urdf: no/such.urdf\n  q0: [0, 0, 0, 0, 0, 0]\n");
  EXPECT_THAT(msg, ContainsRegex(At("bad\\.yaml", 2, "arm\\.urdf") + "the arm's URDF not found: .*/no/such\\.urdf"));
  // relative to the scene's folder, not to the working directory
  EXPECT_THAT(msg, HasSubstr(TempDir() + "/no/such.urdf"));
}

TEST(SceneBadInput, RelativePathsResolveAgainstTheSceneFile) {
  fs::create_directories(TempDir() + "/sub");
  const std::string rel = fs::relative(Urdf(), TempDir() + "/sub").string();
  const Scene s = LoadScene(WriteFile("sub/rel.yaml", "arm:\n  urdf: " + rel +
                                                          "\n  q0: [0.3, 0.7, 1.9, 0, 0.5, 1.9]\n"));
  EXPECT_EQ(s.arm.urdf, fs::path(Urdf()).lexically_normal().string());
}

TEST(SceneBadInput, MissingMeshIsRejected) {
  // a scene mesh
  EXPECT_THAT(LoadError(MinimalArm() + "capsule:\n  mesh: meshes/none.obj\n"),
              ContainsRegex(At("bad\\.yaml", 5, "capsule\\.mesh") + "the capsule's mesh not found: .*/meshes/none\\.obj"));
  // a mesh named by the URDF: a copy of the arm's URDF whose meshes resolve, but for one
  std::ifstream in(Urdf());
  std::string urdf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string mesh_dir = SourcePath("urdf/meshes/");
  for (std::size_t at = 0; (at = urdf.find("filename=\"meshes/", at)) != std::string::npos;) {
    urdf.replace(at, 17, "filename=\"" + mesh_dir);
    at += 10 + mesh_dir.size();
  }
  const std::size_t link3 = urdf.find(mesh_dir + "link3.obj");
  ASSERT_NE(link3, std::string::npos);
  urdf.replace(link3, mesh_dir.size() + 9, mesh_dir + "link3_gone.obj");
  const std::string urdf_path = WriteFile("broken_mesh.urdf", urdf);
  const std::string msg = LoadError("arm:\n  urdf: broken_mesh.urdf\n  q0: [0.3, 0.7, 1.9, 0, 0.5, 1.9]\n");
  EXPECT_THAT(msg, ContainsRegex(At("bad\\.yaml", 2, "arm\\.urdf") + ".*broken_mesh\\.urdf:[0-9]+: .*link3_gone\\.obj"));
}

TEST(SceneBadInput, Q0MustMatchTheUrdfJoints) {
  EXPECT_THAT(LoadError("arm:\n  urdf: " + Urdf() + "\n  q0: [0, 0, 0, 0, 0]\n"),
              ContainsRegex(At("bad\\.yaml", 3, "arm\\.q0") + "expected a list of 6 joint angles \\(rad\\), one per joint of .*rv6sdl\\.urdf, got 5"));
  EXPECT_THAT(LoadError("arm:\n  urdf: " + Urdf() + "\n  q0: [0, 0, 4, 0, 0, 0]\n"),
              ContainsRegex(At("bad\\.yaml", 3, "arm\\.q0\\[2\\]") + "expected an angle within the joint limits"));
  EXPECT_THAT(LoadError(MinimalArm() + "  joint_speed_limit: 50\n"),
              ContainsRegex(At("bad\\.yaml", 4, "arm\\.joint_speed_limit") + "expected a finite number in \\[0, "));
}

TEST(SceneBadInput, UrdfWithTheWrongJointCountIsRejected) {
  // the arm's URDF with joint6 turned into a fixed joint: five revolute joints up to the EPM
  std::ifstream in(Urdf());
  std::string urdf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "<joint name=\"joint6\" type=\"revolute\">";
  const std::size_t at = urdf.find(from);
  ASSERT_NE(at, std::string::npos);
  urdf.replace(at, from.size(), "<joint name=\"joint6\" type=\"fixed\">");
  const std::string mesh_dir = SourcePath("urdf/meshes/");
  for (std::size_t k = 0; (k = urdf.find("filename=\"meshes/", k)) != std::string::npos;) {
    urdf.replace(k, 17, "filename=\"" + mesh_dir);
  }
  WriteFile("five_joints.urdf", urdf);
  EXPECT_THAT(LoadError("arm:\n  urdf: five_joints.urdf\n  q0: [0, 0, 0, 0, 0, 0]\n"),
              ContainsRegex(At("bad\\.yaml", 2, "arm\\.urdf") + ".*five_joints\\.urdf.*6"));
}

TEST(SceneBadInput, CapsuleStartingInsideABarrierIsRejected) {
  EXPECT_THAT(LoadError(MinimalArm() + "capsule:\n  initial: {position: [0, 0, 0.005], rpy: [0, 1.5707963267948966, 0]}\n"),
              ContainsRegex(At("bad\\.yaml", 5, "capsule\\.initial") + "the capsule starts 5 mm inside 'floor'"));
  // touching is fine: the paper scenes start with the capsule against the plate
  EXPECT_EQ(LoadError(MinimalArm() + "capsule:\n  initial: {position: [0, 0, 0.010], rpy: [0, 1.5707963267948966, 0]}\n"), "");
}

TEST(SceneBadInput, TetherThatCannotReachTheCapsuleIsRejected) {
  EXPECT_THAT(LoadError(MinimalArm() + "tether:\n  length: 0.4\n  anchor: {position: [-1, 0, 0.01]}\n"),
              ContainsRegex(At("bad\\.yaml", 5, "tether\\.length") + "expected at least the distance from tether\\.anchor"));
}

TEST(SceneBadInput, ScriptWaypointsMustBeOrderedAndOfOneKind) {
  const std::string head = MinimalArm() + "script:\n  waypoints:\n";
  EXPECT_THAT(LoadError(head + "    - {t: 1, epm_position: [0, 0, 0.2]}\n    - {t: 1, epm_position: [0, 0, 0.2]}\n"),
              ContainsRegex(At("bad\\.yaml", 7, "script\\.waypoints\\[1\\]\\.t") + "expected a time after the previous"));
  EXPECT_THAT(LoadError(head + "    - {t: 0, epm_position: [0, 0, 0.2]}\n    - {t: 1, q: [0, 0, 0, 0, 0, 0]}\n"),
              ContainsRegex("script\\.waypoints\\[1\\]\\.q: expected the same kind as the first waypoint"));
  EXPECT_THAT(LoadError(head + "    - {t: 0}\n"),
              ContainsRegex("script\\.waypoints\\[0\\]\\.t: expected exactly one of q"));
  EXPECT_THAT(LoadError(head + "    - {t: 0, q: [0, 0, 0, 0, 0]}\n"),
              ContainsRegex("script\\.waypoints\\[0\\]\\.q: expected a list of 6 numbers"));
  EXPECT_THAT(LoadError(head + "    - {t: 0, q: [0, 0, 9, 0, 0, 0]}\n"),
              ContainsRegex(At("bad\\.yaml", 6, "script\\.waypoints\\[0\\]\\.q\\[2\\]") + "expected a joint angle within the limits \\[-2\\.25"));
  EXPECT_THAT(LoadError(head + "    - {epm_position: [0, 0, 0.2]}\n"),
              ContainsRegex("script\\.waypoints\\[0\\]\\.t: required key missing"));
  const Scene ok = LoadScene(WriteFile("script.yaml", head + "    - {t: 0, q: [0.3, 0.7, 1.9, 0, 0.5, 1.9]}\n"
                                                              "    - {t: 2, q: [0.2, 0.7, 1.9, 0, 0.5, 1.9]}\n"));
  ASSERT_EQ(ok.script.kind, ScriptSpec::Kind::kJoints);
  EXPECT_EQ(ok.script.waypoints[1].q[0], 0.2);
}

TEST(SceneBadInput, MissingSceneFileIsNamed) {
  try {
    LoadScene(TempDir() + "/none.yaml");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_THAT(e.what(), ContainsRegex("none\\.yaml: cannot read the scene file"));
  }
}

TEST(SceneBadInput, MoreThanOneDocumentIsRejected) {
  EXPECT_THAT(LoadError(MinimalArm() + "---\nrun: {seed: 2}\n"),
              ContainsRegex("bad\\.yaml:[45]:[0-9]+: expected one YAML document, got more"));
}

// On the sensors, the Hall and IMU default rates (100 Hz) must fit the step as a written rate must:
// sampled after physics steps, 100 Hz at dt = 4 ms would silently become 83 Hz.
TEST(SceneBadInput, DefaultSensorRatesMustFitTheStepWhenTheSceneRunsOnTheSensors) {
  const std::string base = MinimalArm() + "physics: {dt: 0.004}\nrun: {log_rate: 50}\n";
  EXPECT_THAT(LoadError(base + "localization: {mode: sensors}\n"),
              ContainsRegex("localization\\.sensors\\.hall\\.rate: expected a rate whose period is a "
                            "whole number of physics steps.*\\(the default; set "));
  EXPECT_EQ(LoadError(base), "");  // truth-noise: the sensors are not sampled
}

// yaml-cpp's LoadAll never returns on these (it allocates without end): each must be one clear
// error at once (a regression hangs this test until ctest's timeout).
TEST(SceneBadInput, TokensThatStartNoValueAreRejectedNotLoopedOn) {
  EXPECT_THAT(LoadError(","), ContainsRegex("bad\\.yaml:1:1: malformed YAML"));
  EXPECT_THAT(LoadError("# a comment\n,\n"), ContainsRegex("bad\\.yaml:2:1: malformed YAML"));
  EXPECT_THAT(LoadError("  ,"), ContainsRegex("bad\\.yaml:1:3: malformed YAML"));
  EXPECT_THAT(LoadError(MinimalArm() + ",\n"), ContainsRegex("bad\\.yaml:[0-9]+:1: malformed YAML"));
  EXPECT_THAT(LoadError("[:"), ContainsRegex("malformed YAML"));
  EXPECT_THAT(LoadError("{:"), ContainsRegex("malformed YAML"));
}

}  // namespace
}  // namespace capsim::sim
