// Friction per pair of bodies (scene `contacts:`, scene/pair_friction.h): the table of every
// pair's coefficient and the rule for pairs not listed, the coefficients no pair uses, the
// section's bad input, and the physics: on a slope between the two coefficients' friction angles,
// the capsule slides at the smaller one's deceleration when the pair is not listed and sticks when
// `contacts:` gives the pair the larger one.
#include <cmath>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "scene/pair_friction.h"
#include "scene/scene_loader.h"
#include "sim/world.h"
#include "tests/sim/pressed_capsule_scene.h"

namespace capsim::sim {
namespace {

using ::testing::HasSubstr;

std::string Sine() { return std::string(CAPSIM_SOURCE_DIR) + "/scenes/sine.yaml"; }

TEST(PairFriction, UnlistedPairsTakeTheSmallerCoefficientAndListedOnesTheirOwn) {
  const Scene s = LoadScene(Sine(), {"capsule.friction=0.45", "contacts=[{between: [plate, capsule], friction: 0.7}]"});
  const PairFriction plate = FrictionOfPair(s, "capsule", "plate");
  EXPECT_TRUE(plate.listed);
  EXPECT_EQ(plate.friction, 0.7);
  const PairFriction floor = FrictionOfPair(s, "capsule", "floor");  // floor 0.5
  EXPECT_FALSE(floor.listed);
  EXPECT_EQ(floor.friction, 0.45);
  EXPECT_EQ(FrictionOfPair(s, "tether", "post_left").friction, 0.2);  // tether 0.3, post 0.2
  // capsule and tether against the floor and the 3 barriers, and the self contacts' two pairs
  EXPECT_EQ(FrictionTable(s).size(), 2u * 4u + 2u);
}

TEST(PairFriction, ACoefficientNoPairUsesIsNamed) {
  // the capsule at 0.6 against the floor (0.5), the plate (0.3) and the posts (0.2): masked everywhere
  const Scene masked = LoadScene(Sine(), {"capsule.friction=0.6", "tether.self_contact=false"});
  ASSERT_EQ(UnusedFrictions(masked).size(), 1u);
  EXPECT_THAT(UnusedFrictions(masked)[0], HasSubstr("capsule.friction 0.6 changes no contact"));
  // at 0.45 it is the floor pair's: used (the floor's 0.5 is then masked by it and the tether's)
  for (const std::string& line : UnusedFrictions(LoadScene(Sine(), {"capsule.friction=0.45", "tether.self_contact=false"})))
    EXPECT_THAT(line, ::testing::Not(HasSubstr("capsule.friction"))) << line;
  // the floor's 0.5 is masked by the capsule's and the tether's 0.3 (the shipped sine)
  const std::vector<std::string> sine = UnusedFrictions(LoadScene(Sine()));
  ASSERT_EQ(sine.size(), 1u);
  EXPECT_THAT(sine[0], HasSubstr("floor.friction 0.5"));
}

TEST(PairFriction, BadEntriesNameTheEntryAndWhatWasExpected) {
  const struct {
    const char* set;
    const char* message;
  } cases[] = {
      {"contacts=[{between: [capsule, nothing], friction: 0.4}]", "expected bodies among capsule, tether, floor, plate"},
      {"contacts=[{between: [plate, floor], friction: 0.4}]", "the capsule or the tether"},
      {"contacts=[{between: [capsule], friction: 0.4}]", "expected [body, body]"},
      {"contacts=[{between: [capsule, plate], friction: -1}]", "contacts[0].friction"},
      {"contacts=[{between: [capsule, plate]}]", "contacts[0].friction"},
      {"contacts=[{between: [capsule, plate], friction: 0.4}, {between: [plate, capsule], friction: 0.5}]",
       "listed before"},
      {"contacts=[{between: [capsule, plate], friction: 0.4, mu: 1}]", "contacts[0].mu"},
  };
  for (const auto& c : cases) {
    try {
      LoadScene(Sine(), {c.set});
      ADD_FAILURE() << c.set << ": accepted";
    } catch (const SceneError& e) {
      EXPECT_THAT(e.what(), HasSubstr(c.message)) << c.set;
      EXPECT_THAT(e.what(), HasSubstr("sine.yaml")) << c.set;
    }
  }
  try {
    LoadScene(Sine(), {"physics.contact=bullet", "contacts=[{between: [capsule, plate], friction: 0.4}]"});
    ADD_FAILURE() << "contacts with Bullet's rows accepted";
  } catch (const SceneError& e) {
    EXPECT_THAT(e.what(), HasSubstr("physics.contact: soft"));
  }
}

// The pressed-capsule scene's capsule (flat-ended), free of the plate and the EPM, resting on the floor with
// gravity tilted by theta along +x (the capsule's axis: it slides, it cannot roll), tan theta =
// 0.375, between the floor's 0.3 and the pair's 0.45. Displacement along x after 1 s.
double SlideAfterOneSecond(const std::vector<PairFrictionSpec>& contacts) {
  Scene s = test_scenes::PressedCapsuleScene();
  s.barriers.clear();
  s.capsule.initial.position = Eigen::Vector3d(0, 0, s.capsule.radius);
  s.tether.anchor.position.z() = s.capsule.radius;
  s.capsule.end_radius = 0.002;  // flat-ended, as the scenes' (a pill this short is nearly a ball: it rolls)
  s.capsule.friction = 0.6;
  s.floor.friction = 0.3;
  s.tether.params.friction = 0.3;
  const double theta = std::atan(0.375);
  s.physics.gravity = 9.81 * Eigen::Vector3d(std::sin(theta), 0, -std::cos(theta));
  s.contacts = contacts;
  World world(s, nullptr);
  for (int i = 0; i < 100; ++i) EXPECT_TRUE(world.Step().ok());  // settle (and start sliding)
  const double x0 = world.X_WC().translation().x(), v0 = world.v_WC().x();
  const int steps = static_cast<int>(std::lround(1.0 / s.physics.dt));
  for (int i = 0; i < steps; ++i) EXPECT_TRUE(world.Step().ok());
  const double x = world.X_WC().translation().x() - x0;
  if (contacts.empty()) {
    // sliding from v0: x = v0 t + a t^2 / 2 with a = g (sin theta - mu cos theta), mu = 0.3; the soft
    // contacts' sliding friction is within 0.1 % of mu (docs/physics.md), 1 % of a here: 3 % allowed
    const double a = 9.81 * (std::sin(theta) - 0.3 * std::cos(theta));
    EXPECT_NEAR(x, v0 + 0.5 * a, 0.03 * (v0 + 0.5 * a));
  }
  return x;
}

TEST(PairFriction, TheCapsuleSlidesAtTheSmallerCoefficientAndSticksAtTheListedOne) {
  EXPECT_GT(SlideAfterOneSecond({}), 0.02);  // a = 0.69 m/s^2: some 35 cm in the second
  PairFrictionSpec pair;
  pair.a = "capsule";
  pair.b = "floor";
  pair.friction = 0.45;
  // sticking at 0.83 of the pair's mu: under 1 um in the second (measured: 1e-11 m)
  EXPECT_LT(std::abs(SlideAfterOneSecond({pair})), 1e-6);
}

}  // namespace
}  // namespace capsim::sim
