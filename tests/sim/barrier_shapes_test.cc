// Barriers of every shape in the world (sim/barrier_shape.h): the soft contacts find them through
// Bullet's narrowphase, so a capsule rests in a lumen read from a mesh and the drag over a plate
// given as a mesh is the drag over the box; bad geometry is refused with one line.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/input_error.h"
#include "scene/scene_chain.h"
#include "scene/scene_loader.h"
#include "sim/run_open_loop.h"
#include "sim/world.h"
#include "tests/sim/mesh_files.h"
#include "tests/sim/pressed_capsule_scene.h"

namespace capsim::sim {
namespace {

using ::testing::HasSubstr;

std::filesystem::path TempDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("capsim_barriers_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// The pressed capsule (tests/sim/pressed_capsule_scene.h) inside a horizontal tube of 40 mm inner
// diameter along x, axis at z = 0.010, instead of under the plate: the EPM above presses it
// against the tube's upper wall, whose top facet (64 round) lies at 0.020 cos(pi / 64) above the axis.
constexpr double kTubeAxisZ = 0.010, kTubeRadius = 0.020;
constexpr int kTubeSides = 64;

Scene CapsuleInTube(const std::string& obj) {
  Scene s = test_scenes::PressedCapsuleScene();
  BarrierSpec tube;
  tube.name = "tube";
  tube.shape = BarrierSpec::Shape::kMesh;
  tube.mesh = obj;
  tube.pose.position = Eigen::Vector3d(0, 0, kTubeAxisZ);
  tube.friction = 0.3;
  s.barriers = {tube};
  const double top = kTubeAxisZ + kTubeRadius * std::cos(M_PI / kTubeSides);
  s.capsule.initial.position.z() = top - s.capsule.radius - 1e-5;
  s.tether.anchor.position.z() = s.capsule.initial.position.z();
  return s;
}

TEST(BarrierShapes, ACapsulePressedIntoAMeshTubeSinksByItsComplianceAndCarriesThePull) {
  const std::filesystem::path dir = TempDir("tube");
  const std::string obj = (dir / "tube.obj").string();
  test_meshes::WriteTubeObj(obj, -0.1, 0.1, kTubeRadius, kTubeSides, 0.005);
  const Scene scene = CapsuleInTube(obj);
  World world(scene, nullptr);
  world.SetEpmPose(test_scenes::EpmAbove());
  for (int i = 0; i < 1500; ++i) {
    const StepResult r = world.Step();
    ASSERT_TRUE(r.ok()) << r.message;
  }
  // statics: the wall carries the magnet's pull less the weight (the one-link tether weighs 1 mg
  // and is 10 mm long: nothing at 1 %)
  const Eigen::Vector3d weight = scene.capsule.mass * scene.physics.gravity;
  const Eigen::Vector3d expected = world.magnetic_wrench().force + weight;
  const Eigen::Vector3d on_wall = world.CapsuleContactForce();
  EXPECT_GT(expected.z(), 1.0);  // pressed up by newtons
  EXPECT_LT((on_wall - expected).norm(), 0.01 * expected.norm())
      << "on the wall " << on_wall.transpose() << " N, pull + weight " << expected.transpose() << " N";
  // it sinks into the top facet by its compliance only: two rim points of stiffness k share the
  // load (the rims' rounding lies flat on the facet), F / (2 k) deep, to 10 % (the load's share
  // between the rims depends on the pitch the field gives)
  const double top = kTubeAxisZ + kTubeRadius * std::cos(M_PI / kTubeSides);
  const double sink = world.X_WC().translation().z() + scene.capsule.radius - top;
  const double k = scene.capsule.contact_stiffness;
  EXPECT_NEAR(sink, expected.z() / (2 * k), 0.1 * expected.z() / (2 * k)) << "sink " << sink * 1e6 << " um";
  // and stays centred in the tube (no side wall touched)
  EXPECT_LT(std::abs(world.X_WC().translation().y()), 1e-4);
  std::filesystem::remove_all(dir);
}

// The drag scene (scenes/drag.yaml) over its 5 mm plate as a box and as a 12-triangle mesh of the
// same box: the capsule's path is the same within 0.1 mm (the faces are the same planes; the mesh
// differs only at the edges, which the capsule does not reach).
TEST(BarrierShapes, TheDragOverAMeshPlateIsTheDragOverTheBoxPlate) {
  const std::filesystem::path dir = TempDir("plate");
  const std::string obj = (dir / "plate.obj").string();
  const std::string scene_file = std::string(CAPSIM_SOURCE_DIR) + "/scenes/drag.yaml";
  const std::vector<std::string> set = {"run.duration=5"};
  const Scene box = LoadScene(scene_file, set);
  ASSERT_EQ(box.barriers[0].name, "plate");
  test_meshes::WriteBoxObj(obj, box.barriers[0].size);
  Scene mesh = box;
  mesh.barriers[0].shape = BarrierSpec::Shape::kMesh;
  mesh.barriers[0].mesh = obj;

  auto trace = [](const Scene& s) {
    ArmModel arm;
    arm.chain = LoadSceneChain(s);
    std::vector<Eigen::Vector3d> path;
    RunOptions o;
    o.after_step = [&](const World& w) -> std::string {
      path.push_back(w.p_WCm());
      return "";
    };
    const RunSummary summary = RunScene(s, &arm, o);
    EXPECT_TRUE(summary.ok) << summary.status;
    return path;
  };
  const std::vector<Eigen::Vector3d> a = trace(box), b = trace(mesh);
  ASSERT_EQ(a.size(), b.size());
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i] - b[i]).norm());
  EXPECT_LT(worst, 1e-4) << "the paths part by " << worst * 1e3 << " mm";
  EXPECT_GT((a.back() - a.front()).norm(), 0.02);  // and the capsule was dragged (31 mm)
  std::filesystem::remove_all(dir);
}

// Every shape Bullet has, as a barrier the capsule is pressed against from below: a plate as a
// box, a plane, a hull and a mesh gives the same statics (the wall carries pull less weight).
TEST(BarrierShapes, EveryShapeCarriesThePressedCapsule) {
  const std::filesystem::path dir = TempDir("shapes");
  const std::string obj = (dir / "plate.obj").string();
  test_meshes::WriteBoxObj(obj, Eigen::Vector3d(0.4, 0.4, 0.005));
  for (const char* kind : {"box", "plane", "hull", "mesh", "cylinder", "sphere"}) {
    Scene s = test_scenes::PressedCapsuleScene();
    BarrierSpec& b = s.barriers[0];
    const std::string shape = kind;
    if (shape == "plane") {
      // its solid half-space above z = 0.030: the normal (its z) points down
      b.shape = BarrierSpec::Shape::kPlane;
      b.pose.position = Eigen::Vector3d(0, 0, 0.030);
      b.pose.rpy = Eigen::Vector3d(M_PI, 0, 0);
    } else if (shape == "hull") {
      b.shape = BarrierSpec::Shape::kHull;
      for (int k = 0; k < 8; ++k)
        b.points.emplace_back(k & 1 ? 0.2 : -0.2, k & 2 ? 0.2 : -0.2, k & 4 ? 0.0025 : -0.0025);
    } else if (shape == "mesh") {
      b.shape = BarrierSpec::Shape::kMesh;
      b.mesh = obj;
    } else if (shape == "cylinder") {
      // a 0.4 m disc, 5 mm thick, its underside at 0.030 (rims rounded by 1.25 mm, far away)
      b.shape = BarrierSpec::Shape::kCylinder;
      b.radius = 0.2;
      b.length = 0.005;
    } else if (shape == "sphere") {
      // a ball of 1 m radius whose bottom is at 0.030: nearly flat under the 20 mm capsule
      b.shape = BarrierSpec::Shape::kSphere;
      b.radius = 1.0;
      b.pose.position = Eigen::Vector3d(0, 0, 1.030);
    }
    World world(s, nullptr);
    world.SetEpmPose(test_scenes::EpmAbove());
    for (int i = 0; i < 1000; ++i) {
      const StepResult r = world.Step();
      ASSERT_TRUE(r.ok()) << kind << ": " << r.message;
    }
    const Eigen::Vector3d expected = world.magnetic_wrench().force + s.capsule.mass * s.physics.gravity;
    EXPECT_LT((world.CapsuleContactForce() - expected).norm(), 0.01 * expected.norm()) << kind;
    // resting against the underside at 0.030 (its sink is microns)
    EXPECT_NEAR(world.X_WC().translation().z(), 0.030 - s.capsule.radius, 2e-5) << kind;
  }
  std::filesystem::remove_all(dir);
}

std::string WorldError(const Scene& s) {
  try {
    World world(s, nullptr);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(BarrierShapes, BadGeometryIsOneLineNamingTheFileAndTheField) {
  const std::filesystem::path dir = TempDir("bad");
  Scene s = test_scenes::PressedCapsuleScene();
  s.file = (dir / "scene.yaml").string();
  BarrierSpec& b = s.barriers[0];
  b.shape = BarrierSpec::Shape::kMesh;
  auto write = [&](const std::string& name, const std::string& text) {
    const std::string path = (dir / name).string();
    std::ofstream(path) << text;
    return path;
  };
  // empty, or no triangles (points and a line only), or unreadable
  for (const auto& [name, text] : {std::pair<std::string, std::string>{"empty.obj", ""},
                                   {"lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n"},
                                   {"garbage.stl", "solid x\n this is not an stl\n"}}) {
    b.mesh = write(name, text);
    const std::string e = WorldError(s);
    EXPECT_THAT(e, HasSubstr("barriers[0].mesh")) << name;
    EXPECT_THAT(e, HasSubstr(name)) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  // absurd size: a 0.4 m plate read as if its file were in mm (x 1000 -> 400 m is fine: below
  // 1 km), and at x 1e4
  b.mesh = (dir / "plate.obj").string();
  test_meshes::WriteBoxObj(b.mesh, Eigen::Vector3d(0.4, 0.4, 0.005));
  b.mesh_scale = 1e4;
  EXPECT_THAT(WorldError(s), HasSubstr("barriers[0].mesh: " + b.mesh + ": expected a mesh between 0.001 m and 1000 m"));
  b.mesh_scale = 1e-3;  // 0.4 mm: a speck
  EXPECT_THAT(WorldError(s), HasSubstr("got 0.0004 m"));
  // every triangle degenerate (three collinear points)
  b.mesh_scale = 1;
  b.mesh = write("flat.obj", "v 0 0 0\nv 0.5 0 0\nv 1 0 0\nf 1 2 3\n");
  EXPECT_THAT(WorldError(s), HasSubstr("every one is degenerate"));
  // a hull of coplanar points
  b.shape = BarrierSpec::Shape::kHull;
  b.mesh.clear();
  b.points = {{0, 0, 0.04}, {0.1, 0, 0.04}, {0, 0.1, 0.04}, {0.1, 0.1, 0.04}};
  EXPECT_THAT(WorldError(s), HasSubstr("barriers[0].points: expected points that span a volume"));
  // a capsule that starts inside a sphere
  b.shape = BarrierSpec::Shape::kSphere;
  b.radius = 0.05;
  b.pose.position = s.capsule.initial.position + Eigen::Vector3d(0, 0, 0.055);
  EXPECT_THAT(WorldError(s), HasSubstr("capsule.initial: the capsule starts 5 mm inside 'plate'"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace capsim::sim
