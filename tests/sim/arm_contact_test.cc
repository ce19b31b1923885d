// The arm's links and the EPM are bodies of the collision world (sim/arm_colliders.h): lowered
// onto the plate, the EPM is found at the step it reaches it, neither before nor a step late, and
// the run stops with a status that names the link, the body, the time and the depth; with
// arm.on_contact: report it goes on and counts the steps.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "scene/scene_chain.h"
#include "scene/scene_loader.h"
#include "sim/run_open_loop.h"
#include "sim/world.h"
#include "tests/sim/mesh_files.h"

namespace capsim::sim {
namespace {

using ::testing::HasSubstr;

constexpr double kPlateTop = 0.035;  // scenes/drag.yaml: plate centre 0.0325, 5 mm thick

// The drag scene with the EPM driven straight down onto the plate over 4 s (about 9 mm/s), to 2-3 mm
// into it, 20 cm beside the capsule (whose magnet it would otherwise pull through the plate).
Scene LoweringScene(const std::string& on_contact) {
  return LoadScene(std::string(CAPSIM_SOURCE_DIR) + "/scenes/drag.yaml",
                   {"script={waypoints: [{t: 0, epm_position: [0.4, 0, 0.12]}, "
                    "{t: 4, epm_position: [0.4, 0, 0.083]}]}",
                    "run.duration=4", "arm.on_contact=" + on_contact});
}

// Lowest point of the EPM cylinder (radius R, length L, axis Ez of X_WE) above the plate, m.
double EpmGap(const Scene& scene, const Eigen::Isometry3d& X_WE) {
  const double a_z = std::abs(X_WE.linear()(2, 2));
  const double lowest = X_WE.translation().z() - 0.5 * scene.epm.length * a_z -
                        scene.epm.radius * std::sqrt(std::max(0.0, 1 - a_z * a_z));
  return lowest - kPlateTop;
}

// A scene's world with its arm, driven by the scene's script.
struct ScriptedWorld {
  explicit ScriptedWorld(const Scene& s)
      : scene(s), arm{LoadSceneChain(s), {}}, world(s, &arm), script(s, arm.chain) {}
  // one step toward the script's targets for the step's end
  StepResult Step() {
    world.SetJointTargets(script(world.time() + world.dt()));
    return world.Step();
  }
  Scene scene;
  ArmModel arm;
  World world;
  ScriptHook script;
};

void ExpectStopAtTheStepOfContact(const Scene& lowering) {
  ScriptedWorld sw(lowering);
  const Scene& scene = sw.scene;
  const World& world = sw.world;
  double gap_before = HUGE_VAL;
  StepResult r;
  while (world.time() < scene.run.duration) {
    gap_before = EpmGap(scene, world.X_WE());
    r = sw.Step();
    if (!r.ok()) break;
  }
  ASSERT_EQ(r.status, StepStatus::kArmContact) << r.message;
  EXPECT_THAT(r.message, HasSubstr("link 'epm' touched 'plate' at t = "));
  EXPECT_THAT(r.message, HasSubstr("mm"));
  const double gap = EpmGap(scene, world.X_WE());
  // Found when the faceted hull, grown by the margin, reaches the plate: the true cylinder is then
  // within the margin of the plate (its facets sit up to 0.19 mm inside it), and was not at the
  // step before. One step moves the EPM down by ~0.02 mm: an error of a step or of a millimetre
  // fails these bounds.
  EXPECT_LT(gap, ArmColliders::kMargin + 1e-6) << "found late: the EPM was already " << -gap << " m in";
  EXPECT_GT(gap_before, ArmColliders::kMargin - 0.2e-3 - 1e-6) << "not found the step before";
  EXPECT_GT(world.time(), 1.0);  // it had 3.4 cm to go
}

TEST(ArmContact, TheEpmLoweredOntoThePlateStopsTheRunAtTheStepOfContact) {
  ExpectStopAtTheStepOfContact(LoweringScene("stop"));
}

// The same plate as a 12-triangle mesh: Bullet's mesh narrowphase, behind the hull test that
// skips the pair while the EPM is clear of the mesh's hull (sim/mesh_culled_pairs.h), finds the
// contact at the same step.
TEST(ArmContact, TheEpmLoweredOntoAMeshPlateStopsTheRunAtTheStepOfContact) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("capsim_arm_contact_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  Scene scene = LoweringScene("stop");
  BarrierSpec& plate = scene.barriers[0];
  ASSERT_EQ(plate.name, "plate");
  plate.shape = BarrierSpec::Shape::kMesh;
  plate.mesh = (dir / "plate.obj").string();
  test_meshes::WriteBoxObj(plate.mesh, plate.size);
  ExpectStopAtTheStepOfContact(scene);
  std::filesystem::remove_all(dir);
}

// With the soft contacts the tether's and the capsule's bodies are objects of the world too,
// paired with the arm's colliders (tether/chain_colliders.h). The EPM lowered onto
// the tether lying on the floor (the plate removed, the capsule's magnet made negligible so that
// nothing is pulled up) 20 cm behind the capsule stops the run at the step it reaches the tether's
// top.
TEST(ArmContact, TheEpmLoweredOntoTheTetherStopsTheRunNamingTheLink) {
  ScriptedWorld sw(LoadScene(std::string(CAPSIM_SOURCE_DIR) + "/scenes/drag.yaml",
                             {"barriers=[]", "capsule.magnet.remanence=1e-6",
                              "script={waypoints: [{t: 0, epm_position: [0.2, 0, 0.12]}, "
                              "{t: 1, epm_position: [0.0, 0, 0.12]}, {t: 5, epm_position: [0.0, 0, 0.04]}]}",
                              "run.duration=5"}));
  const Scene& scene = sw.scene;
  const World& world = sw.world;
  // the EPM's lowest point (its axis is horizontal, along x, 0.1 m long) above the highest tether
  // surface under it (the links there lie flat on the floor; those near the capsule rise to its
  // rear, 20 cm away)
  auto gap = [&]() {
    const Eigen::Isometry3d X_WE = world.X_WE();
    const double a_z = std::abs(X_WE.linear()(2, 2));
    const double lowest = X_WE.translation().z() - 0.5 * scene.epm.length * a_z -
                          scene.epm.radius * std::sqrt(std::max(0.0, 1 - a_z * a_z));
    double top = -HUGE_VAL;
    for (int k = 0; k < world.tether().links(); ++k) {
      const Eigen::Vector3d p = world.tether().LinkPosition(world.tether().TetherLinkIndex(k));
      if (std::abs(p.x() - X_WE.translation().x()) < 0.5 * scene.epm.length + 0.01) top = std::max(top, p.z() + 0.5 * scene.tether.params.diameter);
    }
    return lowest - top;
  };
  double gap_before = HUGE_VAL;
  StepResult r;
  while (world.time() < scene.run.duration) {
    gap_before = gap();
    r = sw.Step();
    if (!r.ok()) break;
  }
  ASSERT_EQ(r.status, StepStatus::kArmContact) << r.message;
  EXPECT_THAT(r.message, HasSubstr("link 'epm' touched 'tether link "));
  // found within the hull's margin of the cylinder and its faceting (0.19 mm), not the step before
  EXPECT_LT(gap(), ArmColliders::kMargin + 1e-6);
  EXPECT_GT(gap_before, ArmColliders::kMargin - 0.2e-3 - 1e-6);
}

TEST(ArmContact, ReportGoesOnAndCountsTheSteps) {
  ScriptedWorld sw(LoweringScene("report"));
  const Scene& scene = sw.scene;
  const World& world = sw.world;
  std::int64_t in_contact = 0;
  while (world.time() < scene.run.duration - 1e-9) {
    const StepResult r = sw.Step();
    ASSERT_TRUE(r.ok()) << r.message;
    in_contact += EpmGap(scene, world.X_WE()) < 0 ? 1 : 0;
  }
  const ArmContactReport& report = world.arm_contacts();
  EXPECT_THAT(report.first, HasSubstr("link 'epm' touched 'plate'"));
  // every step the cylinder is below the plate top is counted (and a few in the margin above it)
  EXPECT_GE(report.steps, in_contact);
  EXPECT_LE(report.steps, in_contact + 10);
  // the deepest is where it ends
  EXPECT_NEAR(report.max_depth, -EpmGap(scene, world.X_WE()), 1e-3);
}

TEST(ArmContact, ClearOfEverythingNothingIsFound) {
  ScriptedWorld sw(LoadScene(std::string(CAPSIM_SOURCE_DIR) + "/scenes/drag.yaml", {"run.duration=1"}));
  while (sw.world.time() < sw.scene.run.duration) ASSERT_TRUE(sw.Step().ok());
  EXPECT_EQ(sw.world.arm_contacts().steps, 0);
}

}  // namespace
}  // namespace capsim::sim
