// The physics world on tiny scenes built in code: precision, passivity, magnetic statics,
// determinism.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "magnetics/cylinder_field.h"
#include "scene/scene_chain.h"
#include "scene/scene_error.h"
#include "scene/scene_loader.h"
#include "sim/world.h"
#include "tests/sim/pressed_capsule_scene.h"

namespace capsim::sim {
namespace {

TEST(Bullet, ScalarIsDouble) { EXPECT_EQ(sizeof(btScalar), sizeof(double)); }

// A scene with the floor far below (no contact), no barriers: a clamped horizontal tether of 10
// links ending in the capsule, the EPM parked 10 m away (|f| ~ 4e-8 N: no input).
Scene FreeTetherScene(double damping, double EI = 1e-4, double dt = 1e-3) {
  Scene s;
  s.floor.pose.position = Eigen::Vector3d(0, 0, -5);
  s.tether.params.links = 10;
  s.tether.params.length = 0.2;
  s.tether.params.mass = 0.01;
  s.tether.params.diameter = 0.006;
  s.tether.params.bending_stiffness = EI;
  s.tether.params.torsional_stiffness = EI;
  s.tether.params.damping = damping;
  s.tether.anchor.position = Eigen::Vector3d(0, 0, 0.5);
  s.capsule.initial.position = Eigen::Vector3d(0.2 + 0.011, 0, 0.5);
  s.capsule.initial.rpy = Eigen::Vector3d(0, M_PI / 2, 0);  // Cz = +x
  s.physics.dt = dt;
  return s;
}

// Energy drift is measured against the energy the swing exchanges (the largest kinetic energy
// reached), since the total itself is near zero with z = 0 as the gravity reference.
struct EnergyTrace {
  double start = 0, end = 0, max_total = -1e300, min_total = 1e300, max_kinetic = 0, max_rise = 0;
};

EnergyTrace RunEnergy(const Scene& scene, tether::SpringMode mode, double seconds) {
  WorldOptions options;
  options.spring_mode = mode;
  World world(scene, nullptr, options);
  EnergyTrace t;
  t.start = world.Energy().total();
  double previous = t.start;
  const int steps = static_cast<int>(seconds / scene.physics.dt);
  for (int i = 0; i < steps; ++i) {
    const StepResult r = world.Step();
    EXPECT_TRUE(r.ok()) << r.message;
    if (!r.ok()) break;
    const TetherEnergy e = world.Energy();
    t.max_total = std::max(t.max_total, e.total());
    t.min_total = std::min(t.min_total, e.total());
    t.max_kinetic = std::max(t.max_kinetic, e.kinetic);
    t.max_rise = std::max(t.max_rise, e.total() - previous);
    previous = e.total();
  }
  t.end = previous;
  return t;
}

// Symplectic Euler with explicit springs conserves a shadow energy: the total stays within
// O(h w) of its start. Released straight, this tether (EI = 1e-2 N m^2, 2 cm links, 5 g capsule)
// oscillates about a ~2 cm sag; its highest mode has w ~ 5e3 rad/s, so h = 0.25 ms keeps h w < 2.
// The bound: 1 % of the exchanged energy (the largest kinetic energy).
// Not asserted: a very soft tether (EI = 1e-4) whipping through large folds loses ~12 % within
// 0.2 s in both spring modes (unexplained).
TEST(World, EnergyIsConservedWithoutDampingInputOrContact) {
  const EnergyTrace t =
      RunEnergy(FreeTetherScene(0.0, 1e-2, 2.5e-4), tether::SpringMode::kExplicit, 10.0);
  ASSERT_GT(t.max_kinetic, 1e-4);
  EXPECT_LT(std::max(t.max_total - t.start, t.start - t.min_total), 0.01 * t.max_kinetic)
      << "start " << t.start << " J, range [" << t.min_total << ", " << t.max_total << "] J";
}

// Implicit (backward-Euler) springs and dampers only remove energy; gravity and inertia are
// integrated by Bullet's symplectic Euler, whose energy error oscillates by O(h w) without drift.
// So: the total never rises above its start by more than that oscillation (1 % of the exchanged
// energy), and after 3 s it has not grown.
TEST(World, EnergyNeverGrowsWithImplicitSpringsAndDamping) {
  for (double damping : {0.0, 1e-4}) {
    const EnergyTrace t =
        RunEnergy(FreeTetherScene(damping, 1e-2, 1e-3), tether::SpringMode::kImplicit, 3.0);
    EXPECT_LE(t.max_total, t.start + 0.01 * t.max_kinetic) << "damping " << damping;
    EXPECT_LE(t.end, t.start) << "damping " << damping;
  }
}

// Capsule pressed from below against a plate (underside z = 0.030) by the EPM 0.1 m above it,
// magnetized along -x, so the mid-plane field at the capsule points along +x (the capsule's
// heading). A 1-link, near-massless free tether (1e-6 kg) leaves the capsule's balance alone.
using test_scenes::EpmAbove;
using test_scenes::PressedCapsuleScene;

// Pressed against the plate, the plate's push plus weight balance the magnetic force:
// f + m g + f_contact = m a. The capsule is round and the magnet symmetric about its axis, so it
// can roll sideways (across the plate, nothing damps that) and it does oscillate by a few mm about
// the field's minimum; so the balance is checked on the average over the second second
// (~6 periods: m <a> ~ m dv / T ~ 1e-3 N). 1 % of |f| (~2.5 N) is the bound; the heading
// follows the local field within 0.01 rad (the tether's joint stiffness 2e-5 N m/rad against
// m |B| ~ 0.1 N m/rad leaves ~1e-4 rad).
// The same holds with the soft contacts (physics.contact: soft, tether/soft_contacts.h), whose
// forces are the springs' at the end of each step.
void ExpectCapsuleSettlesInForceBalance(bool soft_contact) {
  Scene scene = PressedCapsuleScene();
  scene.physics.soft_contact = soft_contact;
  World world(scene, nullptr);
  world.SetEpmPose(EpmAbove());
  const Eigen::Vector3d weight = scene.capsule.mass * scene.physics.gravity;
  Eigen::Vector3d mean_f = Eigen::Vector3d::Zero(), mean_residual = Eigen::Vector3d::Zero();
  int samples = 0;
  for (int i = 0; i < 2000; ++i) {
    const StepResult r = world.Step();
    ASSERT_TRUE(r.ok()) << r.message;
    if (i >= 1000) {
      const Eigen::Vector3d f = world.magnetic_wrench().force;
      mean_f += f;
      mean_residual += f + weight - world.CapsuleContactForce();
      ++samples;
    }
  }
  mean_f /= samples;
  mean_residual /= samples;
  EXPECT_GT(mean_f.z(), 1.0) << "expected an attraction of ~2.5 N upward";
  EXPECT_LT(mean_residual.norm(), 0.01 * mean_f.norm())
      << "mean f " << mean_f.transpose() << " N, mean residual " << mean_residual.transpose() << " N";
  EXPECT_NEAR(world.X_WC().translation().z(), 0.020, 1e-3);  // touching the plate
  const Eigen::Isometry3d X_WE = world.X_WE();
  const Eigen::Vector3d B_W =
      X_WE.linear() * magnetics::CalcCylinderField(scene.epm, X_WE.inverse() * world.p_WCm());
  const double angle = std::acos(std::clamp(B_W.normalized().dot(world.X_WC().linear().col(2)), -1.0, 1.0));
  EXPECT_LT(angle, 0.01);
}

TEST(World, CapsuleUnderFixedEpmSettlesAgainstBarrierInForceBalance) {
  ExpectCapsuleSettlesInForceBalance(false);
}

TEST(World, CapsuleUnderFixedEpmSettlesAgainstBarrierInForceBalanceWithSoftContacts) {
  ExpectCapsuleSettlesInForceBalance(true);
}

// Same scene twice: bit-identical final state (contacts, warm starting and all), with either
// contact model.
TEST(World, SameSceneGivesBitIdenticalState) {
  for (bool soft : {false, true}) {
    std::uint64_t hashes[2];
    for (std::uint64_t& h : hashes) {
      Scene scene = PressedCapsuleScene();
      scene.physics.soft_contact = soft;
      World world(scene, nullptr);
      world.SetEpmPose(EpmAbove());
      for (int i = 0; i < 1000; ++i) ASSERT_TRUE(world.Step().ok());
      h = world.StateHash();
    }
    std::printf("%s contacts: state hash after 1000 steps: %016llx\n", soft ? "soft" : "bullet",
                static_cast<unsigned long long>(hashes[0]));
    EXPECT_EQ(hashes[0], hashes[1]);
  }
}

// physics.friction_passes (a scene key) reaches the soft contacts: one solve per step with 1 (the
// default), up to that many with more, while the drag scene's tether falls onto the floor and its
// capsule settles against the plate.
TEST(World, FrictionPassesReachTheSoftContacts) {
  for (int passes : {1, 3}) {
    const Scene scene = LoadScene(std::string(CAPSIM_SOURCE_DIR) + "/scenes/drag.yaml",
                                  {"physics.friction_passes=" + std::to_string(passes)});
    ArmModel arm;
    arm.chain = LoadSceneChain(scene);
    World world(scene, &arm);
    int most = 0;
    for (int i = 0; i < 300; ++i) {
      ASSERT_TRUE(world.Step().ok());
      most = std::max(most, world.tether().soft_contacts()->passes());
    }
    // 1: never more than one; 3: a re-solve happened, never more than 3 (the settling has contacts
    // at the cone's edge)
    if (passes == 1) EXPECT_EQ(most, 1);
    else EXPECT_GT(most, 1);
    EXPECT_LE(most, passes);
  }
}

// Rolling resistance is a Bullet contact row; the soft contacts have none, so a scene that asks for
// it with them is rejected, naming the keys, instead of silently ignoring them.
TEST(World, RollingResistanceWithSoftContactsIsRejected) {
  Scene scene = PressedCapsuleScene();
  scene.physics.soft_contact = true;
  scene.capsule.rolling_resistance_given = true;
  try {
    World world(scene, nullptr);
    FAIL() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("capsule.rolling_friction"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("physics.contact: bullet"), std::string::npos) << e.what();
  }
}

// The checks stop a run that leaves the world and name the step and the body.
TEST(World, StateCheckNamesStepAndBodyWhenCapsuleLeavesTheWorld) {
  Scene s = FreeTetherScene(1e-5);
  s.tether.anchor_fixed = false;  // the whole chain falls past the floor's box (floor only 2 m wide)
  s.floor.size = Eigen::Vector3d(0.01, 0.01, 0.01);
  s.floor.pose.position = Eigen::Vector3d(3, 0, -5);
  World world(s, nullptr);
  StepResult r;
  for (int i = 0; i < 5000 && r.ok(); ++i) r = world.Step();
  EXPECT_EQ(r.status, StepStatus::kOutOfWorld);
  EXPECT_NE(r.message.find("step "), std::string::npos);
  EXPECT_NE(r.message.find("capsule"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace capsim::sim
