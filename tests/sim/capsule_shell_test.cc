// The capsule's shell shape decides whether it lies flat under a pitch torque (capsule.end_radius).
// Setup: the capsule pressed against a plate by the EPM 0.1 m above, which is displaced 5 mm along
// the capsule's heading, so that the field at the capsule has a vertical part and the magnet a
// pitch torque of ~0.012 N m (exact-point model: 2.47 N m/m x 5 mm). A flat-ended shell touches
// the plate along its 22 mm length: its contact resists up to about N L / 2 = 2.4 N x 0.011 m =
// 0.027 N m, so it stays flat (pitch well under 2 degrees: the rims' rounding of 2 mm and contact
// compliance allow a little). A 20 x 22 mm shell with hemispherical ends is almost a ball: it
// touches at one point, resists nothing and rolls until the magnet aligns with the field (the local
// field is tilted ~9 degrees; more than 5 degrees is required).
#include <cmath>

#include <gtest/gtest.h>

#include "sim/world.h"
#include "tests/sim/pressed_capsule_scene.h"

namespace capsim::sim {
namespace {

Scene PressedUnderOffsetEpm(double end_radius) {
  Scene s = test_scenes::PressedCapsuleScene();
  s.capsule.end_radius = end_radius;
  // the shape alone decides here: no rolling resistance (whose torque would slow the ball-like
  // shell's roll to the field; capsule_rolling_test.cc covers it)
  s.capsule.rolling_friction = 0;
  return s;
}

// Pitch of the heading out of the barrier plane, rad, after 1 s under the offset EPM.
double PitchAfterOneSecond(double end_radius) {
  World world(PressedUnderOffsetEpm(end_radius), nullptr);
  // 5 mm behind: the field tilts the nose up
  world.SetEpmPose(test_scenes::EpmAbove(Eigen::Vector3d(-0.005, 0, 0)));
  for (int i = 0; i < 1000; ++i) {
    const StepResult r = world.Step();
    EXPECT_TRUE(r.ok()) << r.message;
    if (!r.ok()) return NAN;
  }
  const Eigen::Vector3d h = world.X_WC().linear().col(2);
  return std::asin(std::abs(h.z()));
}

TEST(CapsuleShell, FlatEndedShellLiesFlatUnderPitchTorque) {
  EXPECT_LT(PitchAfterOneSecond(0.002), 2.0 * M_PI / 180);
}

TEST(CapsuleShell, BallLikeShellRollsToTheField) {
  EXPECT_GT(PitchAfterOneSecond(0.010), 5.0 * M_PI / 180);
}

}  // namespace
}  // namespace capsim::sim
