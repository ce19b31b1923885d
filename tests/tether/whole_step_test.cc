// The whole-step velocity update (one articulated solve with the body's motion, tether_world.h)
// against Bullet's pass followed by the implicit spring step (the two-stage update). At a fixed
// configuration the spring moment is affine in the velocity, so the two are algebraically the same
// update: (M + h H)(v+ - v) = h (Q - C v + tau(v)) either way (joint_springs.h). They must agree to
// round-off, step after step, for a free and a clamped root, with gravity, a wrench on the capsule,
// joint torques and a tether swinging at up to 3 rad/s per joint.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <bullet/BulletDynamics/Featherstone/btMultiBodyPoint2Point.h>

#include "tests/tether/bare_world.h"
#include "tether/tether_builder.h"

namespace capsim::tether {
namespace {

struct SwingingTether {
  testing::BareWorld bare{btVector3(0, 0, -9.81)};
  std::unique_ptr<TetherBody> tether;

  SwingingTether(bool whole_step, bool fixed) {
    bare.world->SetWholeStep(whole_step);
    TetherParams p;
    p.links = 12;
    p.length = 0.3;
    p.bending_stiffness = 1e-4;
    p.damping = 1e-5;
    CapsuleBody capsule;
    const Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();
    capsule.X_WC = X_WR * Eigen::Translation3d(p.length + 0.5 * capsule.length, 0, 0) *
                   Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY());
    TetherBuildOptions o;
    o.anchor_fixed = fixed;
    o.soft_contacts = true;  // no boxes: no contacts, and no Bullet colliders
    std::string error;
    tether = BuildTether(p, &capsule, X_WR, o, &error);
    EXPECT_TRUE(tether) << error;
    EXPECT_TRUE(tether->AddToWorld(bare.world.get()));
    btMultiBody* mb = tether->multibody();
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < mb->getNumLinks(); ++i) {
      btQuaternion q(btVector3(u(rng), u(rng), u(rng)).normalized(), 0.3 * u(rng));
      const btScalar quat[4] = {q.x(), q.y(), q.z(), q.w()};
      mb->setJointPosMultiDof(i, quat);
      const btScalar w[3] = {3 * u(rng), 3 * u(rng), 3 * u(rng)};
      mb->setJointVelMultiDof(i, w);
    }
    if (!fixed) {
      mb->setBaseOmega(btVector3(0.5, -0.2, 0.3));
      mb->setBaseVel(btVector3(0.1, 0.05, -0.02));
    }
  }

  void Step(int k) {
    btMultiBody* mb = tether->multibody();
    const int c = tether->capsule_link();
    const double s = std::sin(0.05 * k);
    mb->addLinkForce(c, btVector3(0.02 * s, -0.01, 0.005));
    mb->addLinkTorque(c, btVector3(1e-4, 2e-4 * s, -1e-4));
    mb->addJointTorqueMultiDof(3, 1, 1e-4 * s);
    bare.Step(1e-3);
    tether->RefreshKinematics();  // as sim::World does: the next step may then skip its pass
  }

  std::vector<double> State() const {
    const btMultiBody* mb = tether->multibody();
    std::vector<double> x(mb->getVelocityVector(), mb->getVelocityVector() + 6 + mb->getNumDofs());
    for (int i = 0; i < mb->getNumLinks(); ++i)
      for (int k = 0; k < 4; ++k) x.push_back(mb->getLink(i).m_jointPos[k]);
    const btVector3 p = mb->getBasePos();
    x.insert(x.end(), {p.x(), p.y(), p.z()});
    return x;
  }
};

class WholeStep : public ::testing::TestWithParam<bool> {};

// Midway the base is moved (setBasePos, setWorldToBaseRot) and someone runs forward kinematics at
// another pose and restores the joints: the whole step must not reuse stale link poses.
// Tolerance: measured 4e-16 / 9e-16 of the largest speed after one step and 2.8e-15 / 1.3e-15 after
// 300 (clamped / free): round-off of two O(links) recursions. 1e-12 leaves room for other
// compilers and a chaotic chain's growth of it, and still fails any missing or mis-signed term
// (dropping the rotational velocity product c_w fails it at once).
TEST_P(WholeStep, EqualsBulletsPassFollowedByTheSpringStep) {
  const bool fixed = GetParam();
  SwingingTether whole(true, fixed), two_stage(false, fixed);
  double speed = 0;
  for (double v : whole.State()) speed = std::max(speed, std::abs(v));
  for (int k = 0; k < 300; ++k) {
    if (k == 100) {  // the base moved between steps: the link poses must follow
      for (SwingingTether* t : {&whole, &two_stage}) {
        btMultiBody* mb = t->tether->multibody();
        mb->setBasePos(mb->getBasePos() + btVector3(0.01, -0.02, 0.005));
        mb->setWorldToBaseRot(btQuaternion(btVector3(1, 1, 0).normalized(), 0.2) * mb->getWorldToBaseRot());
      }
    }
    if (k == 200) {  // someone's forward kinematics at another pose, the joints then restored
      for (SwingingTether* t : {&whole, &two_stage}) {
        btMultiBody* mb = t->tether->multibody();
        btScalar saved[4];
        std::copy(mb->getJointPosMultiDof(2), mb->getJointPosMultiDof(2) + 4, saved);
        const btScalar other[4] = {0.3, 0, 0, std::sqrt(1 - 0.09)};
        mb->setJointPosMultiDof(2, other);
        btAlignedObjectArray<btQuaternion> q;
        btAlignedObjectArray<btVector3> m;
        mb->forwardKinematics(q, m);
        mb->setJointPosMultiDof(2, saved);
      }
    }
    whole.Step(k);
    two_stage.Step(k);
    ASSERT_EQ(whole.bare.world->WholeStepBodies(), 1);
    ASSERT_EQ(two_stage.bare.world->WholeStepBodies(), 0);
    const std::vector<double> a = whole.State(), b = two_stage.State();
    double diff = 0;
    for (size_t i = 0; i < a.size(); ++i) diff = std::max(diff, std::abs(a[i] - b[i]));
    ASSERT_LT(diff, 1e-12 * speed) << "step " << k;
  }
}

// A tether with a multibody constraint (here a point-to-point pin of its last link) would have
// solver rows, which need Bullet's own articulated pass: it takes the two-stage update while the
// constraint is in the world. (Bullet 3.24 left this pin unsolved either way, measured: the link
// moved 8.6 mm in 50 steps, pinned or not; presumably because a body without colliders has no
// simulation island (id -1) and split islands hand such constraints to no solve. The choice is
// still the safe one.)
TEST(WholeStepChoice, ConstrainedTetherTakesBulletsPass) {
  SwingingTether t(true, true);
  btMultiBody* mb = t.tether->multibody();
  const int last = mb->getNumLinks() - 1;
  t.tether->RefreshKinematics();
  btMultiBodyPoint2Point p2p(mb, last, nullptr, btVector3(0, 0, 0),
                             mb->getLink(last).m_cachedWorldTransform.getOrigin());
  t.bare.world->addMultiBodyConstraint(&p2p);
  for (int k = 0; k < 5; ++k) {
    t.Step(k);
    ASSERT_EQ(t.bare.world->WholeStepBodies(), 0);
  }
  t.bare.world->removeMultiBodyConstraint(&p2p);
  t.Step(5);
  EXPECT_EQ(t.bare.world->WholeStepBodies(), 1);
}

INSTANTIATE_TEST_SUITE_P(Root, WholeStep, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "Clamped" : "Free"; });

}  // namespace
}  // namespace capsim::tether
