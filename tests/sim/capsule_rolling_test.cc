// Rolling resistance (capsule.rolling_friction) on the flat-ended capsule shell.
// Setup: the capsule (a cylinder with 2 mm rounded rims, 12 g) pressed against a plate by the EPM
// 0.1 m above it (attraction ~2.4 N, exact-point model). The magnet's torque has no part about its
// own magnetization axis, so only the contact and the (here negligible) tether act on the roll.
// 1. At rest with no input the roll must not gain energy. Measured with rolling_friction 0: the
//    roll rate grows from 0 to ~150 rad/s in 3 s (Bullet's cylinder-box contact manifold feeds the
//    roll; the hemispherical shell does not), whatever the solver iterations (10-200) or the
//    sliding friction; a resistance of 1e-5 m (the default) holds it at zero.
// 2. When the EPM steps 4 mm sideways, the lateral magnetic force rolls the capsule across the
//    plate to the new equilibrium under the EPM; with rolling resistance 1e-4 m (the line and sine
//    scenes) it comes to rest there instead of rocking like a ball in a bowl.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "sim/world.h"
#include "tests/sim/pressed_capsule_scene.h"

namespace capsim::sim {
namespace {

Scene PressedUnderEpm(double rolling_friction) {
  Scene s = test_scenes::PressedCapsuleScene();
  s.capsule.end_radius = 0.002;
  s.capsule.rolling_friction = rolling_friction;
  s.physics.soft_contact = false;  // rolling resistance is a property of Bullet's contact rows
  return s;
}

struct Rolling {
  double max_roll_rate_early = 0;  // |w . heading| over the first 0.5 s, rad/s
  double max_roll_rate_late = 0;   // ... over the last 0.5 s
  double y_final = 0;              // capsule centre, m
};

// 3 s under the EPM centred above the capsule; at 0.5 s the EPM moves side_step_y sideways.
Rolling RunUnderEpm(double rolling_friction, double side_step_y) {
  World world(PressedUnderEpm(rolling_friction), nullptr);
  Eigen::Isometry3d X_WE = test_scenes::EpmAbove();
  world.SetEpmPose(X_WE);
  Rolling out;
  const int steps = 3000, window = 500;
  for (int i = 0; i < steps; ++i) {
    if (i == 500) {
      X_WE.translation().y() = side_step_y;
      world.SetEpmPose(X_WE);
    }
    const StepResult r = world.Step();
    EXPECT_TRUE(r.ok()) << r.message;
    if (!r.ok()) return out;
    const double roll_rate = std::abs(world.w_WC().dot(world.X_WC().linear().col(2)));
    if (i < window) out.max_roll_rate_early = std::max(out.max_roll_rate_early, roll_rate);
    if (i >= steps - window) out.max_roll_rate_late = std::max(out.max_roll_rate_late, roll_rate);
  }
  out.y_final = world.X_WC().translation().y();
  return out;
}

TEST(CapsuleRolling, ResistanceIsOnByDefault) {
  EXPECT_GT(Scene().capsule.rolling_friction, 0);
}

TEST(CapsuleRolling, RestingFlatShellGainsNoRollEnergy) {
  const Rolling r = RunUnderEpm(Scene().capsule.rolling_friction, 0.0);
  // no input: the roll stays still (measured 0.0011 rad/s peak while the contact settles in the
  // first steps, 0 after); 0.01 rad/s is a tenth of a degree per 0.2 s, far below the ~150 rad/s
  // reached without resistance
  EXPECT_LT(r.max_roll_rate_early, 0.01);
  EXPECT_LE(r.max_roll_rate_late, r.max_roll_rate_early);
  EXPECT_LT(std::abs(r.y_final), 1e-4);
}

TEST(CapsuleRolling, SideStepRollsToTheNewEquilibriumAndStops) {
  const double step = 0.004;
  const Rolling r = RunUnderEpm(1e-4, step);
  // it rolled across (not stuck: the 4 mm offset's lateral force beats 1e-4 m x 2.4 N / 10 mm =
  // 0.024 N) and came to rest near the EPM's new footprint (measured y = 4.06 mm; 0.5 mm bounds
  // the dead band of a rolling resistance that stops it where the lateral force falls below that
  // 0.024 N) instead of rocking on (without resistance: > 100 rad/s after 2.5 s)
  EXPECT_NEAR(r.y_final, step, 5e-4);
  EXPECT_LT(r.max_roll_rate_late, 1e-3);
}

}  // namespace
}  // namespace capsim::sim
