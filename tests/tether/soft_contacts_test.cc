// Soft tether contacts (tether/soft_contacts.h): the sphere-box distance, the point velocities they
// use against finite differences, and the physics a resting or sliding tether must show. (The
// solver's Cartesian loads are checked in articulated_solve_test.cc.)
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "tests/tether/bare_world.h"
#include "tether/soft_contacts.h"
#include "tether/tether_builder.h"

namespace capsim::tether {
namespace {

constexpr double kG = 9.81;

TEST(SoftContacts, SphereBoxDistanceOutsideAFaceAnEdgeAndInside) {
  ContactBox box;
  box.X_WB = Eigen::Isometry3d(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  box.X_WB.translation() = Eigen::Vector3d(1, 2, 3);
  box.half_extents = Eigen::Vector3d(0.1, 0.2, 0.3);
  const Eigen::Matrix3d R = box.X_WB.linear();
  auto world = [&](const Eigen::Vector3d& p_B) { return Eigen::Vector3d(box.X_WB * p_B); };
  // above the +z face
  SphereBoxDistance d = DistanceSphereBox(box, world({0.05, -0.1, 0.35}), 0.02);
  EXPECT_NEAR(d.distance, 0.03, 1e-12);
  EXPECT_LT((d.normal_W - R.col(2)).norm(), 1e-12);
  EXPECT_LT((d.surface_point_W - world({0.05, -0.1, 0.3})).norm(), 1e-12);
  // beyond the edge x = +0.1, z = +0.3, diagonally
  d = DistanceSphereBox(box, world({0.13, 0, 0.34}), 0.01);
  EXPECT_NEAR(d.distance, 0.05 - 0.01, 1e-12);
  EXPECT_LT((d.normal_W - R * Eigen::Vector3d(0.6, 0, 0.8)).norm(), 1e-12);
  // inside, nearest the -y face
  d = DistanceSphereBox(box, world({0.0, -0.19, 0.0}), 0.005);
  EXPECT_NEAR(d.distance, -0.01 - 0.005, 1e-12);
  EXPECT_LT((d.normal_W + R.col(1)).norm(), 1e-12);
  EXPECT_LT((d.surface_point_W - world({0.0, -0.2, 0.0})).norm(), 1e-12);
}

// The floor: a 2 m x 2 m x 0.2 m box, top face through the origin, tilted about y by `tilt` rad.
ContactBox Floor(double friction, double tilt = 0) {
  ContactBox box;
  box.X_WB = Eigen::Isometry3d(Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()));
  box.X_WB.translation() = box.X_WB.linear() * Eigen::Vector3d(0, 0, -0.1);
  box.half_extents = Eigen::Vector3d(1, 1, 0.1);
  box.friction = friction;
  return box;
}

struct FloorTether {
  testing::BareWorld bare{btVector3(0, 0, -kG)};
  std::unique_ptr<TetherBody> tether;
  TetherParams params;

  // A free tether (no clamp, no capsule), 20 mm links, laid straight along the floor's x (tilted
  // with it) with its axis `lift` above the surface plus its radius.
  FloorTether(int links, double friction, double tilt, double lift, double damping = 1e-4,
              double contact_damping = 100, int friction_passes = 1) {
    params.links = links;
    params.length = 0.02 * links;
    params.mass = 0.001 * links;
    params.friction = friction;
    params.damping = damping;
    TetherBuildOptions o;
    o.anchor_fixed = false;
    o.soft_contacts = true;
    o.soft_contact_obstacles = {BoxObstacle(Floor(friction, tilt))};
    o.tether_contact_damping = contact_damping;
    o.friction_passes = friction_passes;
    Eigen::Isometry3d X_WR(Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()));
    X_WR.translation() = X_WR.linear() * Eigen::Vector3d(-0.5 * params.length, 0, 0.5 * params.diameter + lift);
    std::string error;
    tether = BuildTether(params, nullptr, X_WR, o, &error);
    EXPECT_TRUE(tether) << error;
    EXPECT_TRUE(tether->AddToWorld(bare.world.get()));
  }
  bool Step(double dt) {
    bare.Step(dt);
    tether->RefreshKinematics();
    const btMultiBody* mb = tether->multibody();
    const btScalar* v = mb->getVelocityVector();
    for (int i = 0; i < 6 + mb->getNumDofs(); ++i)
      if (!std::isfinite(v[i]) || std::abs(v[i]) > 100) return false;
    return true;
  }
  Eigen::Vector3d CentreOfMass() const {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < params.links; ++k) c += tether->LinkPose(tether->TetherLinkIndex(k)).translation();
    return c / params.links;
  }
  double TotalEnergy() const {
    return tether->KineticEnergy() + tether->GravityEnergy(Eigen::Vector3d(0, 0, -kG)) +
           tether->ElasticEnergy() + tether->soft_contacts()->ElasticEnergy();
  }
  // Steps h `steps` times; the largest rise of TotalEnergy over one step, J (NaN: a step failed).
  double MaxEnergyRise(int steps, double h = 1e-3) {
    double previous = TotalEnergy(), max_rise = 0;
    for (int i = 0; i < steps; ++i) {
      if (!Step(h)) return std::nan("");
      const double e = TotalEnergy();
      max_rise = std::max(max_rise, e - previous);
      previous = e;
    }
    return max_rise;
  }
};

// Dropped 1 mm, a 20-link tether comes to rest with the floor carrying its weight (the contact
// forces sum to m g within 0.1 %) and its axis sunk by weight per length / stiffness (the model's
// static deflection, 0.49 N/m / 1e5 N/m^2 = 4.9 um, within 1 %).
TEST(SoftContacts, TetherRestsOnTheFloorWithItsWeightCarried) {
  FloorTether t(20, 0.3, 0, 0.001);
  for (int i = 0; i < 1000; ++i) ASSERT_TRUE(t.Step(1e-3)) << "step " << i;
  const double weight = t.params.mass * kG;
  EXPECT_NEAR(t.tether->soft_contacts()->ForceOnObstacle(0).z(), -weight, 1e-3 * weight);
  const double sink = weight / t.params.length / 1e5;
  EXPECT_NEAR(0.5 * t.params.diameter - t.CentreOfMass().z(), sink, 0.01 * sink);
}

// On a plane tilted below the friction angle (tan 0.2 = 0.20 < mu = 0.3) the tether stays put (the
// bristles hold it: < 10 um in 1 s); above it (tan 0.4 = 0.42) it slides down with
// a = g (sin a - mu cos a), ~1.1 m/s^2: the coefficient recovered from the measured acceleration
// (over 0.2-0.5 s, after the landing) is mu within 2 % (measured 0.3009 at 1 ms, 0.3018-0.3019 at
// 2 ms, for 1, 2 and 4 passes; 0.3076 before each step's end set the next slide damper exactly,
// without the passes' 5 % dead band).
// For every number of friction passes: 1 (friction lagged by a step), 2 (one re-solve: most steps
// end at the limit, where the bristle cap matters) and 4; each at 1 ms and at the scenes' 2 ms.
class FrictionPasses : public ::testing::TestWithParam<std::tuple<int, double>> {
 protected:
  int passes() const { return std::get<0>(GetParam()); }
  double h() const { return std::get<1>(GetParam()); }
  int Steps(double seconds) const { return static_cast<int>(std::lround(seconds / h())); }
};

TEST_P(FrictionPasses, TetherOnAnInclineSticksBelowTheFrictionAngleAndSlidesAbove) {
  const double mu = 0.3;
  {
    FloorTether t(10, mu, 0.2, 0, 1e-4, 100, passes());
    for (int i = 0; i < Steps(0.1); ++i) ASSERT_TRUE(t.Step(h()));
    const Eigen::Vector3d start = t.CentreOfMass();
    for (int i = 0; i < Steps(1.0); ++i) ASSERT_TRUE(t.Step(h())) << "step " << i;
    EXPECT_LT((t.CentreOfMass() - start).norm(), 1e-5);
  }
  {
    const double tilt = 0.4;
    FloorTether t(10, mu, tilt, 0, 1e-4, 100, passes());
    for (int i = 0; i < Steps(0.2); ++i) ASSERT_TRUE(t.Step(h()));
    const Eigen::Vector3d p0 = t.CentreOfMass();
    for (int i = 0; i < Steps(0.15); ++i) ASSERT_TRUE(t.Step(h()));
    const Eigen::Vector3d p1 = t.CentreOfMass();
    for (int i = 0; i < Steps(0.15); ++i) ASSERT_TRUE(t.Step(h()));
    const Eigen::Vector3d p2 = t.CentreOfMass();
    const double a = ((p2 - p1) - (p1 - p0)).norm() / (0.15 * 0.15);
    EXPECT_GT(a, 0.5 * kG * (std::sin(tilt) - mu * std::cos(tilt)));  // it slides, accelerating
    const double mu_measured = (std::sin(tilt) - a / kG) / std::cos(tilt);
    std::printf("passes %d, h %g: mu measured %.4f\n", passes(), h(), mu_measured);
    EXPECT_NEAR(mu_measured, mu, 0.02 * mu);
  }
}
TEST(SoftContacts, RejectsFrictionPassesOutsideItsRange) {
  EXPECT_THROW(SoftContacts({}, {}, 0), std::invalid_argument);
  EXPECT_THROW(SoftContacts({}, {}, SoftContacts::kMaxPasses + 1), std::invalid_argument);
  EXPECT_NO_THROW(SoftContacts({}, {}, SoftContacts::kMaxPasses));
}

// Dropped 5 mm with friction and tether damping, the total energy (kinetic, gravity, joint and
// contact springs) never grows: backward Euler on passive springs and dampers, and friction only
// dissipates. Bound per step 1e-9 J (round-off and the first-order bristle reset at a stick/slide
// change, ~(mu f_n)^2 / 2k ~ 1e-10 J per contact).
TEST_P(FrictionPasses, DroppedTetherNeverGainsEnergy) {
  FloorTether t(10, 0.3, 0, 0.005, 1e-4, 100, passes());
  EXPECT_LT(t.MaxEnergyRise(Steps(1.0), h()), 1e-9);  // NaN (a failed step) fails it too
  EXPECT_LT(t.tether->KineticEnergy(), 1e-9);  // and it came to rest
}
// A tether pulled sideways at one end by a force ramping to 1.2x its whole friction over 1 s: the
// links near the pull slide first, the others stick, and between them links sit at the cone's
// edge, where the passes run out (it swings about its far end). The friction the floor takes,
// summed over the links, stays within the cone: on average within 1 % (measured 0.984-0.993
// with 1, 2 and 4 passes at 1 and 2 ms), at every step within 10 % (1.02-1.08: the lagged or
// unconverged mode of a single step). Without the bristle cap (soft_contacts.cc, Commit), a contact kept sticking
// outside the cone carried its excess on: 1.035 / 1.76 with 2 passes, 1.042 / 1.86 with 4.
TEST_P(FrictionPasses, FrictionStaysInTheConeWhileATetherIsPulledSideways) {
  const double mu = 0.3;
  FloorTether t(10, mu, 0, 0, 1e-4, 100, passes());
  for (int i = 0; i < Steps(0.1); ++i) ASSERT_TRUE(t.Step(h()));  // settled
  const double limit = mu * t.params.mass * kG;
  const int pulled = t.tether->TetherLinkIndex(t.params.links - 1);
  const Eigen::Vector3d c0 = t.CentreOfMass();
  double sum_ratio = 0, max_ratio = 0;
  int n = 0;
  for (int i = 0; i < Steps(1.5); ++i) {
    const double f = 1.2 * limit * std::min(1.0, i * h() / 1.0);
    t.tether->multibody()->addLinkForce(pulled, btVector3(0, f, 0));
    ASSERT_TRUE(t.Step(h())) << "step " << i;
    double ft = 0, fn = 0;
    for (int k = 0; k < t.params.links; ++k) {
      const Eigen::Vector3d F = t.tether->soft_contacts()->ForceOnObstacle(0, k);
      ft += F.head<2>().norm();
      fn += std::max(0.0, -F.z());
    }
    if (i * h() >= 0.3) {  // from 0.36x the friction on (the ratio is of the pull-carrying forces)
      sum_ratio += ft / (mu * fn);
      max_ratio = std::max(max_ratio, ft / (mu * fn));
      ++n;
    }
  }
  const Eigen::Vector3d c1 = t.CentreOfMass();
  std::printf("passes %d, h %g: friction / cone mean %.4f max %.4f; COM moved %.3f m\n", passes(), h(),
              sum_ratio / n, max_ratio, (c1 - c0).y());
  EXPECT_GT((c1 - c0).y(), 0.1);  // it moved: the pull beat the friction
  EXPECT_LT(sum_ratio / n, 1.01);
  EXPECT_LT(max_ratio, 1.1);
}

// Landing on a frictionless floor with a sideways speed, the tether keeps it: no contact may
// stick, not even in its first step (a new contact sticking until its first step's end would stop
// 99 % of the sideways speed at the landing, h D / m ~ 2 per link). Within 0.1 %:
// only the joints' and the contacts' normal damping act, and neither along y.
TEST_P(FrictionPasses, LandingOnAFrictionlessFloorKeepsTheSidewaysSpeed) {
  FloorTether t(10, 0.0, 0, 0.002, 1e-4, 100, passes());
  const double speed = 0.1;  // m/s along y, the whole tether
  t.tether->multibody()->setBaseVel(btVector3(0, speed, 0));
  for (int i = 0; i < Steps(0.05); ++i) ASSERT_TRUE(t.Step(h()));  // it lands after ~20 ms
  ASSERT_GT(t.tether->soft_contacts()->ActiveContacts(), 0);
  const Eigen::Vector3d p0 = t.CentreOfMass();
  for (int i = 0; i < Steps(0.1); ++i) ASSERT_TRUE(t.Step(h()));
  const double v = (t.CentreOfMass() - p0).y() / 0.1;
  EXPECT_NEAR(v, speed, 1e-3 * speed) << passes() << " passes, h " << h();
}

INSTANTIATE_TEST_SUITE_P(SoftContacts, FrictionPasses,
                         ::testing::Combine(::testing::Values(1, 2, 4), ::testing::Values(1e-3, 2e-3)));

// A case that needs the articulated solve about the joint pivots (tether/articulated_solve.cc; with
// the COM form it blows up within 0.1 s of landing, +164 J in one step): a 30-link free tether with
// light joint damping (1e-5, the scenes'), every velocity perturbed by up to 5 cm/s or rad/s,
// dropped 17 mm onto a floor with friction (stiff contacts: h D ~ 6x a link's mass). Its energy
// never rises (same 1e-9 J bound per step as above) and it comes to rest. Also with 10x the contact
// damping, where it matters when a speculative contact's spring starts: stretched across the gap
// it would pull the point toward the surface (+6e-7 J at the landing), and with such contacts off
// the point would sink unresisted (+5e-4 J); it starts at the touch (soft_contacts.cc).
class LightlyDampedDrop : public ::testing::TestWithParam<double> {};

TEST_P(LightlyDampedDrop, TetherDroppedWithSpinNeverGainsEnergy) {
  FloorTether t(30, 0.3, 0, 0.017, 1e-5, GetParam());
  btMultiBody* mb = t.tether->multibody();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  mb->setBaseOmega(btVector3(u(rng), u(rng), u(rng)));
  mb->setBaseVel(btVector3(u(rng), u(rng), u(rng)));
  for (int i = 0; i < mb->getNumLinks(); ++i) {
    const btScalar w[3] = {u(rng), u(rng), u(rng)};
    mb->setJointVelMultiDof(i, w);
  }
  EXPECT_LT(t.MaxEnergyRise(2000), 1e-9);
  EXPECT_LT(t.tether->KineticEnergy(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(ContactDamping, LightlyDampedDrop, ::testing::Values(100.0, 1000.0));

// Pressed hard onto the floor from a hairline gap (each 1 g link pushed down by 0.5 N besides its
// weight: 500 m/s^2, so the unconstrained step closes 0.5 mm against a 0.2 mm gap): the contacts
// must be found in the first step, speculatively, as the gap closes within it. The whole step
// reads the start-of-step velocities (zero here), so it finds them only through the bodies'
// accelerations (SoftContacts::Begin's free_acceleration); without them it found none, the
// tether sank 0.3 mm unresisted in that step and landed at 0.5 m/s. Both updates then agree
// (the two-stage one finds them through Bullet's v_free) to 1 % of the static sink.
TEST(SoftContacts, PressedFromAHairlineGapTouchesInTheFirstStep) {
  double sink[2] = {0, 0};
  for (bool whole : {true, false}) {
    FloorTether t(10, 0.5, 0, 2e-4);
    t.bare.world->SetWholeStep(whole);
    btMultiBody* mb = t.tether->multibody();
    auto push = [&] {
      mb->addBaseForce(btVector3(0, 0, -0.5));
      for (int i = 0; i < mb->getNumLinks(); ++i) mb->addLinkForce(i, btVector3(0, 0, -0.5));
    };
    push();
    ASSERT_TRUE(t.Step(1e-3));
    EXPECT_EQ(t.bare.world->WholeStepBodies(), whole ? 1 : 0);
    EXPECT_EQ(t.tether->soft_contacts()->ActiveContacts(), 2 * t.params.links) << (whole ? "whole" : "two-stage");
    double deepest = 0;
    for (int k = 0; k < 300; ++k) {
      push();
      ASSERT_TRUE(t.Step(1e-3));
      deepest = std::max(deepest, 0.5 * t.params.diameter - t.CentreOfMass().z());
    }
    sink[whole ? 0 : 1] = deepest;
  }
  // static sink (0.5 N + weight) / (k = 1e5 N/m^2 x 20 mm) = 0.25 mm, reached with little
  // overshoot (measured 0.256 mm either way; without the accelerations 0.39 mm)
  EXPECT_GT(sink[0], 2.5e-4);
  EXPECT_LT(sink[0], 3e-4);
  EXPECT_NEAR(sink[0], sink[1], 0.01 * 2.5e-4);
}

// Sliding on the floor with its contacts held (a tether resting 20 um deep, pushed along the floor
// at up to 0.1 m/s and spinning about the vertical: sticking and sliding contacts, none
// speculative), the whole step and the two-stage update find the same contacts and modes and agree
// to round-off, as without contacts (tests/tether/whole_step_test.cc): the contact impedance acts on
// J x in both. Measured 9e-16 of the speeds over 200 steps (7e-5 with the loads acting on the
// acceleration instead, no B kappa in articulated_solve.cc); 1e-10 allows for a mode decision
// taken at a slightly different force.
TEST(SoftContacts, WholeStepEqualsTheTwoStageUpdateWhileSliding) {
  std::vector<std::vector<double>> states[2];
  for (bool whole : {true, false}) {
    FloorTether t(10, 0.3, 0, -2e-5);
    t.bare.world->SetWholeStep(whole);
    btMultiBody* mb = t.tether->multibody();
    // at rest first, so that the contacts exist when it is pushed: a new contact's first mode is
    // guessed from the unconstrained speed, which the two updates estimate differently (v + h F / m
    // per body, Bullet's coupled v_free), and pushed at once the two runs differed by 8e-6 of the
    // speeds; later modes follow from the end-of-step forces, which agree
    for (int k = 0; k < 10; ++k) ASSERT_TRUE(t.Step(1e-3));
    mb->setBaseVel(btVector3(0.1, -0.05, 0));
    mb->setBaseOmega(btVector3(0, 0, 0.4));
    for (int k = 0; k < 200; ++k) {
      ASSERT_TRUE(t.Step(1e-3));
      EXPECT_EQ(t.bare.world->WholeStepBodies(), whole ? 1 : 0);
      const btScalar* v = mb->getVelocityVector();
      states[whole ? 0 : 1].emplace_back(v, v + 6 + mb->getNumDofs());
    }
  }
  double speed = 0, diff = 0;
  for (size_t k = 0; k < states[0].size(); ++k)
    for (size_t i = 0; i < states[0][k].size(); ++i) {
      speed = std::max(speed, std::abs(states[1][k][i]));
      diff = std::max(diff, std::abs(states[0][k][i] - states[1][k][i]));
    }
  ASSERT_GT(speed, 0.01);
  EXPECT_LT(diff, 1e-10 * speed) << diff / speed;
}

// The point velocities the contacts use (BodyVelocities: omega and v of each COM in W) against the
// finite difference of the link poses over a tiny position step. Step 1e-6 s at rates ~1: the
// first-order error is ~1e-6 relative; 1e-5 allows for it.
// The contact search skips pairs early (a sphere farther from a box than it can travel in the
// step; a body whose COM is farther from a box than its reach): over random bends, speeds, step
// sizes, rotated boxes and rolling and non-rolling spheres it must find exactly the pairs a brute
// force finds with the same criterion (touching, or closing the gap within the step at the
// unconstrained speed, with and without the whole step's accelerations). Measured: 1149 contacts
// over 300 trials, 109 of them speculative; it fails (a pair missed) with the spin left out of the
// travel bound, or with the box cull on a wrong COM position.
TEST(SoftContacts, ContactSearchFindsExactlyThePairsOfABruteForceSearch) {
  TetherParams p;
  p.links = 8;
  TetherBuildOptions o;
  o.anchor_fixed = false;
  std::string error;
  auto t = BuildTether(p, nullptr, Eigen::Isometry3d::Identity(), o, &error);
  ASSERT_TRUE(t) << error;
  btMultiBody* mb = t->multibody();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1), pos(0, 1);
  const double l = p.length / p.links;
  int found = 0, speculative = 0;
  for (int trial = 0; trial < 300; ++trial) {
    for (int i = 0; i < mb->getNumLinks(); ++i) {
      btQuaternion q(btVector3(u(rng), u(rng), u(rng)).normalized(), 0.5 * u(rng));
      const btScalar quat[4] = {q.x(), q.y(), q.z(), q.w()};
      mb->setJointPosMultiDof(i, quat);
      btScalar w[3] = {30 * u(rng), 30 * u(rng), 30 * u(rng)};
      mb->setJointVelMultiDof(i, w);
    }
    // spin as large as the translation (30 rad/s x ~2 cm of reach): both close gaps
    mb->setBaseOmega(btVector3(30 * u(rng), 30 * u(rng), 30 * u(rng)));
    mb->setBaseVel(btVector3(0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng)));
    t->RefreshKinematics();
    std::vector<ContactShape> shapes;
    for (int link = -1; link < mb->getNumLinks(); ++link) {
      ContactShape shape;
      shape.link = link;
      shape.centres_B = {Eigen::Vector3d(-0.25 * l, 0, 0), Eigen::Vector3d(0.25 * l, 0, 0)};
      shape.radius = 0.003 + 0.005 * pos(rng);
      shape.rolls = link % 2 == 0;
      shape.axis_B = Eigen::Vector3d::UnitX();
      shape.stiffness = 100;
      shapes.push_back(shape);
    }
    std::vector<ContactBox> boxes(3);
    for (ContactBox& box : boxes) {
      box.X_WB = Eigen::Isometry3d(Eigen::Quaterniond::UnitRandom());
      box.X_WB.translation() = Eigen::Vector3d(0.2 * pos(rng) - 0.02, 0.05 * u(rng), 0.05 * u(rng));
      box.half_extents = Eigen::Vector3d(0.005 + 0.05 * pos(rng), 0.005 + 0.05 * pos(rng), 0.005 + 0.05 * pos(rng));
    }
    const double h = 1e-3 + 4e-3 * pos(rng);
    const bool with_acceleration = trial % 2 == 1;
    std::vector<Eigen::Matrix<double, 6, 1>> acceleration(mb->getNumLinks() + 1);
    for (auto& a : acceleration) a << 300 * u(rng), 300 * u(rng), 300 * u(rng), 30 * u(rng), 30 * u(rng), 30 * u(rng);
    std::vector<ContactObstacle> obstacles;
    for (const ContactBox& box : boxes) obstacles.push_back(BoxObstacle(box));
    SoftContacts contacts(shapes, obstacles);
    contacts.Begin(*mb, h, with_acceleration ? &acceleration : nullptr);
    // brute force: every sphere against every box
    std::vector<Eigen::Matrix<double, 6, 1>> v;
    BodyVelocities(*mb, &v);
    int expected = 0;
    for (const ContactShape& shape : shapes) {
      const Eigen::Isometry3d X_WB = t->LinkPose(shape.link);
      Eigen::Matrix<double, 6, 1> v_free = v[shape.link + 1];
      if (with_acceleration) v_free += h * acceleration[shape.link + 1];
      for (const Eigen::Vector3d& c_B : shape.centres_B)
        for (const ContactBox& box : boxes) {
          const SphereBoxDistance d = DistanceSphereBox(box, X_WB * c_B, shape.radius);
          const Eigen::Vector3d r = (shape.rolls ? d.surface_point_W : Eigen::Vector3d(X_WB * c_B)) - X_WB.translation();
          const Eigen::Vector3d v_p = v_free.tail<3>() + v_free.head<3>().cross(r);
          const bool touching = d.distance < 0, closing = d.distance < -h * d.normal_W.dot(v_p);
          expected += touching || closing;
          speculative += !touching && closing;
        }
    }
    ASSERT_EQ(contacts.ActiveContacts(), expected) << "trial " << trial;
    found += expected;
  }
  std::printf("%d contacts found over the trials, %d of them speculative\n", found, speculative);
  EXPECT_GT(found, 300);      // the search had pairs to find
  EXPECT_GT(speculative, 30);  // and gaps closed within a step among them
}

TEST(SoftContacts, BodyVelocitiesMatchTheFiniteDifferenceOfThePoses) {
  for (bool fixed : {true, false}) {
    testing::BareWorld bare(btVector3(0, 0, 0));
    TetherParams p;
    p.links = 6;
    CapsuleBody capsule;
    capsule.X_WC = Eigen::Isometry3d(Eigen::Translation3d(p.length + 0.5 * capsule.length, 0, 0) *
                                     Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
    TetherBuildOptions o;
    o.anchor_fixed = fixed;
    std::string error;
    auto t = BuildTether(p, &capsule, Eigen::Isometry3d::Identity(), o, &error);
    ASSERT_TRUE(t) << error;
    btMultiBody* mb = t->multibody();
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < mb->getNumLinks(); ++i) {
      btQuaternion q(btVector3(u(rng), u(rng), u(rng)).normalized(), 0.5 * u(rng));
      const btScalar quat[4] = {q.x(), q.y(), q.z(), q.w()};
      mb->setJointPosMultiDof(i, quat);
    }
    if (!fixed) {
      mb->setBaseOmega(btVector3(u(rng), u(rng), u(rng)));
      mb->setBaseVel(btVector3(u(rng), u(rng), u(rng)));
    }
    for (int i = 0; i < mb->getNumLinks(); ++i) {
      btScalar w[3] = {u(rng), u(rng), u(rng)};
      mb->setJointVelMultiDof(i, w);
    }
    t->RefreshKinematics();
    std::vector<Eigen::Matrix<double, 6, 1>> v;
    BodyVelocities(*mb, &v);
    std::vector<Eigen::Isometry3d> before;
    for (int link = -1; link < mb->getNumLinks(); ++link) before.push_back(t->LinkPose(link));
    const double h = 1e-6;
    mb->stepPositionsMultiDof(h);
    t->RefreshKinematics();
    for (int link = -1; link < mb->getNumLinks(); ++link) {
      const Eigen::Isometry3d after = t->LinkPose(link);
      const Eigen::Vector3d v_fd = (after.translation() - before[link + 1].translation()) / h;
      const Eigen::AngleAxisd turn(after.linear() * before[link + 1].linear().transpose());
      const Eigen::Vector3d w_fd = turn.axis() * turn.angle() / h;
      const double scale = 1 + v[link + 1].norm();
      EXPECT_LT((v_fd - v[link + 1].tail<3>()).norm(), 1e-5 * scale) << "fixed " << fixed << " link " << link;
      EXPECT_LT((w_fd - v[link + 1].head<3>()).norm(), 1e-5 * scale) << "fixed " << fixed << " link " << link;
    }
  }
}

}  // namespace
}  // namespace capsim::tether
