// ArticulatedSolver against Bullet's own articulated-body pass: with no armature it must be
// Bullet's M^-1 (calcAccelerationDeltasMultiDof); with armature A its result x must satisfy
// (M + A) x = tau, checked through Bullet's M^-1 as x = M^-1 (tau - A x).
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "tests/tether/bare_world.h"
#include "tether/articulated_solve.h"
#include "common/skew.h"
#include "tether/bullet_convert.h"
#include "tether/soft_contacts.h"
#include "tether/tether_builder.h"

namespace capsim::tether {
namespace {

struct Chain {
  testing::BareWorld bare{btVector3(0, 0, 0)};
  std::unique_ptr<TetherBody> tether;
  btAlignedObjectArray<btScalar> r;
  btAlignedObjectArray<btVector3> v;
  btAlignedObjectArray<btMatrix3x3> m;

  // A bent chain with a capsule at its end (so links differ), posed off every symmetry.
  Chain(int links, bool fixed) {
    TetherParams p;
    p.links = links;
    p.length = 0.3;
    p.mass = 0.02;
    CapsuleBody capsule;
    Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();
    X_WR.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    X_WR.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
    capsule.X_WC = X_WR * Eigen::Translation3d(p.length + 0.5 * capsule.length, 0, 0) *
                   Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY());
    TetherBuildOptions o;
    o.anchor_fixed = fixed;
    std::string error;
    tether = BuildTether(p, &capsule, X_WR, o, &error);
    EXPECT_TRUE(tether) << error;
    EXPECT_TRUE(tether->AddToWorld(bare.world.get()));
    btMultiBody* mb = tether->multibody();
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-0.4, 0.4);
    for (int i = 0; i < mb->getNumLinks(); ++i) {
      btQuaternion q(btVector3(u(rng), u(rng), u(rng)).normalized(), u(rng));
      const btScalar quat[4] = {q.x(), q.y(), q.z(), q.w()};
      mb->setJointPosMultiDof(i, quat);
    }
    // Bullet's caches (and ours: the link poses) at this configuration; dt = 0 leaves the state.
    mb->forwardKinematics(m_scratch_q, m_scratch_m);
    mb->computeAccelerationsArticulatedBodyAlgorithmMultiDof(0, r, v, m, false, false, false);
  }
  std::vector<double> BulletMinv(const std::vector<double>& tau) {
    std::vector<double> out(tau.size());
    tether->multibody()->calcAccelerationDeltasMultiDof(tau.data(), out.data(), r, v);
    return out;
  }
  btAlignedObjectArray<btQuaternion> m_scratch_q;
  btAlignedObjectArray<btVector3> m_scratch_m;
};

std::vector<double> RandomForce(int n, bool fixed, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> tau(n);
  for (int i = 0; i < n; ++i) tau[i] = (fixed && i < 6) ? 0 : 1e-3 * u(rng);
  return tau;
}

double MaxAbs(const std::vector<double>& a) {
  double m = 0;
  for (double x : a) m = std::max(m, std::abs(x));
  return m;
}

// Tolerance: both are O(N) recursions in double precision on inertias spanning ~1e-9..1e-2; the
// results agree to round-off, 1e-9 of their size leaves ample margin and catches any frame or
// sign slip (those give O(1) differences).
constexpr double kRelTol = 1e-9;

class ArticulatedSolve : public ::testing::TestWithParam<bool> {};

TEST_P(ArticulatedSolve, WithoutArmatureEqualsBulletInverseMass) {
  const bool fixed = GetParam();
  Chain c(8, fixed);
  const int n = 6 + c.tether->multibody()->getNumDofs();
  ArticulatedSolver solver;
  for (unsigned seed : {1u, 2u, 3u}) {
    const std::vector<double> tau = RandomForce(n, fixed, seed);
    const std::vector<double> ref = c.BulletMinv(tau);
    std::vector<double> x(n);
    solver.Solve(*c.tether->multibody(), {}, tau.data(), x.data());
    const double scale = MaxAbs(ref);
    ASSERT_GT(scale, 0);
    for (int i = 0; i < n; ++i) EXPECT_NEAR(x[i], ref[i], kRelTol * scale) << "dof " << i;
  }
}

TEST_P(ArticulatedSolve, WithArmatureSolvesMassPlusArmature) {
  const bool fixed = GetParam();
  Chain c(8, fixed);
  btMultiBody* mb = c.tether->multibody();
  const int n = 6 + mb->getNumDofs();
  // SPD blocks comparable to the link inertias (~1e-6 kg m^2), so both terms matter.
  std::vector<Eigen::Matrix3d> A(mb->getNumLinks());
  for (int i = 0; i < mb->getNumLinks(); ++i) {
    Eigen::Matrix3d B = Eigen::Matrix3d::Random() * 1e-3;
    A[i] = B * B.transpose() + 1e-7 * (i + 1) * Eigen::Matrix3d::Identity();
  }
  const std::vector<double> tau = RandomForce(n, fixed, 5);
  std::vector<double> x(n);
  ArticulatedSolver solver;
  solver.Solve(*mb, A, tau.data(), x.data());
  std::vector<double> rhs = tau;  // tau - A x
  for (int i = 0; i < mb->getNumLinks(); ++i) {
    const int o = 6 + mb->getLink(i).m_dofOffset;
    const Eigen::Vector3d Ax = A[i] * Eigen::Vector3d(x[o], x[o + 1], x[o + 2]);
    for (int k = 0; k < 3; ++k) rhs[o + k] -= Ax[k];
  }
  const std::vector<double> back = c.BulletMinv(rhs);
  const double scale = MaxAbs(x);
  ASSERT_GT(scale, 0);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(back[i], x[i], kRelTol * scale) << "dof " << i;
  // and the armature changed the answer (else the check above would be the first test again)
  const std::vector<double> plain = c.BulletMinv(tau);
  double diff = 0;
  for (int i = 0; i < n; ++i) diff = std::max(diff, std::abs(plain[i] - x[i]));
  EXPECT_GT(diff, 0.1 * scale);
}

// Sets the body's generalized velocity (Bullet's ordering; base entries ignored when fixed).
void SetVelocity(btMultiBody* mb, const std::vector<double>& v) {
  if (!mb->hasFixedBase()) {
    mb->setBaseOmega(btVector3(v[0], v[1], v[2]));
    mb->setBaseVel(btVector3(v[3], v[4], v[5]));
  }
  for (int i = 0; i < mb->getNumLinks(); ++i) {
    btScalar w[3] = {0, 0, 0};
    for (int k = 0; k < mb->getLink(i).m_dofCount; ++k) w[k] = v[6 + mb->getLink(i).m_dofOffset + k];
    mb->setJointVelMultiDof(i, w);
  }
}

// Each body's 6 x n spatial Jacobian (COM, world axes), column by column from BodyVelocities.
std::vector<Eigen::MatrixXd> BodyJacobians(btMultiBody* mb) {
  const int n = 6 + mb->getNumDofs();
  std::vector<Eigen::MatrixXd> J(mb->getNumLinks() + 1, Eigen::MatrixXd::Zero(6, n));
  std::vector<Eigen::Matrix<double, 6, 1>> v;
  for (int i = 0; i < n; ++i) {
    if (mb->hasFixedBase() && i < 6) continue;
    std::vector<double> e(n, 0.0);
    e[i] = 1;
    SetVelocity(mb, e);
    BodyVelocities(*mb, &v);
    for (size_t b = 0; b < J.size(); ++b) J[b].col(i) = v[b];
  }
  SetVelocity(mb, std::vector<double>(n, 0.0));
  return J;
}

// With Cartesian loads (added spatial inertia B_b and force f_b on some bodies, base included) x
// must satisfy (M + sum J_b^T B_b J_b) x = tau + sum J_b^T f_b, checked through Bullet's M^-1 as
// x = M^-1 (tau + sum J_b^T (f_b - B_b J_b x)); the Jacobians come from BodyVelocities, which
// tests/tether/soft_contacts_test.cc checks against finite differences.
TEST_P(ArticulatedSolve, WithBodyLoadsSolvesMassPlusLoads) {
  const bool fixed = GetParam();
  Chain c(8, fixed);
  btMultiBody* mb = c.tether->multibody();
  const int n = 6 + mb->getNumDofs();
  const std::vector<Eigen::MatrixXd> J = BodyJacobians(mb);
  std::vector<BodyLoad> loads(mb->getNumLinks() + 1);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (size_t b = 0; b < loads.size(); b += 2) {  // every other body, the base among them
    Eigen::Matrix<double, 3, 6> Jp;  // a point 5 mm off the COM: the contacts' shape of load
    const Eigen::Vector3d r(0.005 * u(rng), 0.005 * u(rng), 0.005 * u(rng));
    Jp << 0, r.z(), -r.y(), 1, 0, 0, -r.z(), 0, r.x(), 0, 1, 0, r.y(), -r.x(), 0, 0, 0, 1;
    Eigen::Matrix3d D = Eigen::Matrix3d::Random() * 0.03;
    D = D * D.transpose();  // ~1e-3 kg, the links' mass
    loads[b].inertia = Jp.transpose() * D * Jp;
    for (int k = 0; k < 6; ++k) loads[b].force[k] = 1e-3 * u(rng);
    loads[b].active = true;
  }
  const std::vector<double> tau = RandomForce(n, fixed, 9);
  std::vector<double> x(n);
  ArticulatedSolver solver;
  solver.Solve(*mb, {}, tau.data(), x.data(), &loads);
  const Eigen::Map<const Eigen::VectorXd> xv(x.data(), n);
  Eigen::VectorXd rhs = Eigen::Map<const Eigen::VectorXd>(tau.data(), n);
  for (size_t b = 0; b < loads.size(); ++b) {
    if (!loads[b].active || (b == 0 && fixed)) continue;
    rhs += J[b].transpose() * (loads[b].force - loads[b].inertia * (J[b] * xv));
  }
  const std::vector<double> back = c.BulletMinv(std::vector<double>(rhs.data(), rhs.data() + n));
  const double scale = MaxAbs(x);
  ASSERT_GT(scale, 0);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(back[i], x[i], kRelTol * scale) << "dof " << i;
  // BodyDelta is J_b x
  for (int link = -1; link < mb->getNumLinks(); ++link) {
    const Eigen::Matrix<double, 6, 1> expected = J[link + 1] * xv;
    EXPECT_LT((solver.BodyDelta(link) - expected).norm(), kRelTol * scale + 1e-15) << "body " << link;
  }
  const std::vector<double> plain = c.BulletMinv(tau);
  double diff = 0;
  for (int i = 0; i < n; ++i) diff = std::max(diff, std::abs(plain[i] - x[i]));
  EXPECT_GT(diff, 0.1 * scale);
}

// The tether on the floor: every link held by two stiff contact points (h D = 2e-3 kg each, 6x the
// 0.67 g link: the soft contacts' default at a 1 ms step), joint armature h (C + h K) as the springs
// give it, a 30-link chain bent by up to 0.2 rad per joint. x must match a dense LDLT solve of
// (M + sum J^T B J + A) x = tau + sum J^T f, with M = sum J_b^T I_b J_b assembled from the body
// Jacobians (no inversion). Measured |x - x_dense| / |x_dense| (free / clamped): the COM-form
// recursion with dense 6x6 shifts 4.5e-2 / 1.1e-4 (its rounding grows ~4x per link, enough to
// blow long and lightly damped tethers up), the COM form with block shifts 3.9e-9 / 4.9e-11, the
// pivot form (articulated_solve.cc) 1.4e-11 / 6.9e-13. Tolerance 1e-9: fails both COM forms (free
// root), with room above the pivot form's 1.4e-11 for other compilers' rounding.
TEST_P(ArticulatedSolve, LongLoadedChainMatchesADenseSolve) {
  const bool fixed = GetParam();
  testing::BareWorld bare{btVector3(0, 0, 0)};
  TetherParams p;
  p.links = 30;
  p.length = 0.6;
  p.mass = 0.02;
  TetherBuildOptions o;
  o.anchor_fixed = fixed;
  std::string error;
  std::unique_ptr<TetherBody> tether = BuildTether(p, nullptr, Eigen::Isometry3d::Identity(), o, &error);
  ASSERT_TRUE(tether) << error;
  ASSERT_TRUE(tether->AddToWorld(bare.world.get()));
  btMultiBody* mb = tether->multibody();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (int i = 0; i < mb->getNumLinks(); ++i) {
    btQuaternion q(btVector3(u(rng), u(rng), u(rng)).normalized(), u(rng));
    const btScalar quat[4] = {q.x(), q.y(), q.z(), q.w()};
    mb->setJointPosMultiDof(i, quat);
  }
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
  mb->forwardKinematics(scratch_q, scratch_m);
  const int n = 6 + mb->getNumDofs();
  const int first = fixed ? 6 : 0, m = n - first;
  const std::vector<Eigen::MatrixXd> J = BodyJacobians(mb);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, m);
  Eigen::VectorXd rhs(m);
  std::vector<double> tau(n, 0.0);
  for (int i = first; i < n; ++i) tau[i] = 1e-6 * u(rng);
  for (int i = 0; i < m; ++i) rhs[i] = tau[first + i];
  std::vector<BodyLoad> loads(mb->getNumLinks() + 1);
  for (size_t b = 0; b < loads.size(); ++b) {
    const int link = static_cast<int>(b) - 1;
    const btTransform T = link < 0 ? mb->getBaseWorldTransform() : mb->getLink(link).m_cachedWorldTransform;
    const Eigen::Matrix3d R = ToEigenRotation(T);
    const btVector3 I = link < 0 ? mb->getBaseInertia() : mb->getLinkInertia(link);
    const double mass = link < 0 ? mb->getBaseMass() : mb->getLinkMass(link);
    Eigen::Matrix<double, 6, 6> inertia = Eigen::Matrix<double, 6, 6>::Zero();
    inertia.topLeftCorner<3, 3>() = R * ToEigen(I).asDiagonal() * R.transpose();
    inertia.bottomRightCorner<3, 3>() = mass * Eigen::Matrix3d::Identity();
    for (double along : {-0.005, 0.005}) {
      const Eigen::Vector3d r = R.col(0) * along;
      Eigen::Matrix<double, 3, 6> Jp;
      Jp << -Skew(r), Eigen::Matrix3d::Identity();
      loads[b].inertia += Jp.transpose() * (2e-3 * Eigen::Matrix3d::Identity()) * Jp;
    }
    for (int k = 0; k < 6; ++k) loads[b].force[k] = 1e-4 * u(rng);
    loads[b].active = true;
    if (b == 0 && fixed) continue;
    const Eigen::MatrixXd Jb = J[b].rightCols(m);
    H += Jb.transpose() * (inertia + loads[b].inertia) * Jb;
    rhs += Jb.transpose() * loads[b].force;
  }
  std::vector<Eigen::Matrix3d> armature(mb->getNumLinks());
  for (int i = 0; i < mb->getNumLinks(); ++i) {
    armature[i] = Eigen::Vector3d(5e-7, 1e-6, 1e-6).asDiagonal();
    const int o = 6 + mb->getLink(i).m_dofOffset - first;
    H.block<3, 3>(o, o) += armature[i];
  }
  const Eigen::VectorXd dense = H.ldlt().solve(rhs);
  std::vector<double> x(n);
  ArticulatedSolver solver;
  solver.Solve(*mb, armature, tau.data(), x.data(), &loads);
  const Eigen::VectorXd ours = Eigen::Map<const Eigen::VectorXd>(x.data(), n).tail(m);
  EXPECT_LT((ours - dense).norm(), 1e-9 * dense.norm());
}

// The body in motion (PrepareMotion): the solve of a whole step must be Bullet's own velocity
// update, v_free - v = h M^-1 (Q_applied + tau_joint - C(q, v) v), which
// computeAccelerationsArticulatedBodyAlgorithmMultiDof(h) applies (the Coriolis, centrifugal and
// gyroscopic terms in Bullet's spatial form, ours in classical COM accelerations: an independent
// derivation). Joint speeds up to 3 rad/s (the centripetal terms are then ~0.2 m/s^2 on 37 mm
// links, against ~1.5 m/s^2 from the forces), forces ~1 mN on 0.7 g links. Same tolerance as above.
struct MotionCase {
  bool moving, pushed;
};

void SetRandomMotion(btMultiBody* mb, const MotionCase& m, unsigned seed, std::vector<double>* joint_torque) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const int n = 6 + mb->getNumDofs();
  std::vector<double> v(n, 0.0);
  for (int i = 0; i < n; ++i) v[i] = m.moving ? (i < 6 ? 0.5 : 3.0) * u(rng) : 0;
  SetVelocity(mb, v);
  joint_torque->assign(n, 0.0);
  mb->clearForcesAndTorques();
  if (!m.pushed) return;
  auto vec = [&](double scale) { return btVector3(scale * u(rng), scale * u(rng), scale * u(rng)); };
  if (!mb->hasFixedBase()) {
    mb->addBaseForce(vec(1e-3));
    mb->addBaseTorque(vec(1e-5));
  }
  for (int i = 0; i < mb->getNumLinks(); ++i) {
    mb->addLinkForce(i, vec(1e-3));
    mb->addLinkTorque(i, vec(1e-5));
    for (int k = 0; k < 3; ++k) {
      const double t = 1e-5 * u(rng);
      mb->addJointTorqueMultiDof(i, k, t);
      (*joint_torque)[6 + mb->getLink(i).m_dofOffset + k] = t;
    }
  }
}

// The applied wrenches Bullet holds, per body (index link + 1), (torque, force) about the COM.
std::vector<Eigen::Matrix<double, 6, 1>> AppliedWrenches(const btMultiBody& mb) {
  std::vector<Eigen::Matrix<double, 6, 1>> w(mb.getNumLinks() + 1);
  w[0] << ToEigen(mb.getBaseTorque()), ToEigen(mb.getBaseForce());
  for (int i = 0; i < mb.getNumLinks(); ++i) w[i + 1] << ToEigen(mb.getLinkTorque(i)), ToEigen(mb.getLinkForce(i));
  return w;
}

// x = our one-solve velocity change over h with the body's current motion and wrenches.
std::vector<double> MotionSolve(btMultiBody* mb, ArticulatedSolver* solver, double h,
                                const std::vector<double>& joint_torque,
                                const std::vector<Eigen::Matrix3d>& armature = {},
                                const std::vector<BodyLoad>* loads = nullptr, std::vector<double> tau = {}) {
  const int n = 6 + mb->getNumDofs();
  std::vector<Eigen::Matrix<double, 6, 1>> velocities;
  BodyVelocities(*mb, &velocities);
  const std::vector<Eigen::Matrix<double, 6, 1>> wrenches = AppliedWrenches(*mb);
  if (tau.empty()) tau.assign(n, 0.0);
  for (int i = 0; i < n; ++i) tau[i] += h * joint_torque[i];
  solver->Prepare(*mb, armature);
  solver->PrepareMotion({&velocities, &wrenches, h});
  std::vector<double> x(n);
  solver->Solve(tau.data(), x.data(), loads);
  return x;
}

TEST_P(ArticulatedSolve, InMotionEqualsBulletsVelocityUpdate) {
  const bool fixed = GetParam();
  Chain c(8, fixed);
  btMultiBody* mb = c.tether->multibody();
  ASSERT_TRUE(ArticulatedSolver::CanSolveMotion(*mb));
  const int n = 6 + mb->getNumDofs();
  const double h = 1e-3;
  for (const MotionCase m : {MotionCase{true, false}, MotionCase{false, true}, MotionCase{true, true}}) {
    SCOPED_TRACE(std::string(m.moving ? "moving" : "at rest") + (m.pushed ? ", pushed" : ""));
    std::vector<double> joint_torque;
    SetRandomMotion(mb, m, 21, &joint_torque);
    const std::vector<double> v0(mb->getVelocityVector(), mb->getVelocityVector() + n);
    ArticulatedSolver solver;
    const std::vector<double> x = MotionSolve(mb, &solver, h, joint_torque);
    mb->computeAccelerationsArticulatedBodyAlgorithmMultiDof(h, c.r, c.v, c.m, false, false, false);
    std::vector<double> ref(n);
    for (int i = 0; i < n; ++i) ref[i] = mb->getVelocityVector()[i] - v0[i];
    SetVelocity(mb, v0);
    const double scale = MaxAbs(ref);
    ASSERT_GT(scale, 1e-6);
    for (int i = 0; i < n; ++i) EXPECT_NEAR(x[i], ref[i], kRelTol * scale) << "dof " << i;
    if (m.moving) {  // the velocity terms matter: at rest the same state gives another answer
      std::vector<double> zero(n, 0.0), jt;
      SetVelocity(mb, zero);
      ArticulatedSolver still;
      const std::vector<double> x_still = MotionSolve(mb, &still, h, joint_torque);
      SetVelocity(mb, v0);
      double diff = 0;
      for (int i = 0; i < n; ++i) diff = std::max(diff, std::abs(x_still[i] - x[i]));
      EXPECT_GT(diff, 0.05 * scale);
    }
  }
  // and a fresh Prepare drops the motion: back to the zero-velocity solve
  ArticulatedSolver solver;
  std::vector<double> joint_torque;
  SetRandomMotion(mb, {true, true}, 22, &joint_torque);
  MotionSolve(mb, &solver, h, joint_torque);
  const std::vector<double> tau = RandomForce(n, fixed, 23);
  std::vector<double> x(n);
  solver.Solve(*mb, {}, tau.data(), x.data());
  const std::vector<double> ref = c.BulletMinv(tau);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(x[i], ref[i], kRelTol * MaxAbs(ref)) << "dof " << i;
}

// Motion together with armature, Cartesian loads and tau: x must satisfy
// (M + A + sum J^T B J) x = tau + sum J^T f + h (Q - C v), checked through Bullet's M^-1 as
// x = M^-1 (tau + sum J^T (f - B J x) - A x) + y, y = h M^-1 (Q - C v) the motion-only solve
// (equal to Bullet's update, the test above).
TEST_P(ArticulatedSolve, InMotionWithArmatureAndLoads) {
  const bool fixed = GetParam();
  Chain c(8, fixed);
  btMultiBody* mb = c.tether->multibody();
  const int n = 6 + mb->getNumDofs();
  const double h = 1e-3;
  const std::vector<Eigen::MatrixXd> J = BodyJacobians(mb);
  std::vector<Eigen::Matrix3d> A(mb->getNumLinks());
  for (int i = 0; i < mb->getNumLinks(); ++i) A[i] = Eigen::Vector3d(5e-7, 1e-6, 1e-6).asDiagonal();
  std::vector<BodyLoad> loads(mb->getNumLinks() + 1);
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1, 1);
  for (size_t b = 0; b < loads.size(); ++b) {
    Eigen::Matrix<double, 3, 6> Jp;
    const Eigen::Vector3d r(0.005 * u(rng), 0.005 * u(rng), 0.005 * u(rng));
    Jp << -Skew(r), Eigen::Matrix3d::Identity();
    loads[b].inertia = Jp.transpose() * (2e-3 * Eigen::Matrix3d::Identity()) * Jp;
    for (int k = 0; k < 6; ++k) loads[b].force[k] = 1e-6 * u(rng);
    loads[b].active = true;
  }
  std::vector<double> joint_torque;
  SetRandomMotion(mb, {true, true}, 33, &joint_torque);
  const std::vector<double> tau = RandomForce(n, fixed, 34);
  ArticulatedSolver solver;
  const std::vector<double> y = MotionSolve(mb, &solver, h, joint_torque);
  const std::vector<double> x = MotionSolve(mb, &solver, h, joint_torque, A, &loads, tau);
  const Eigen::Map<const Eigen::VectorXd> xv(x.data(), n);
  Eigen::VectorXd rhs = Eigen::Map<const Eigen::VectorXd>(tau.data(), n);
  for (size_t b = 0; b < loads.size(); ++b) {
    if (b == 0 && fixed) continue;
    rhs += J[b].transpose() * (loads[b].force - loads[b].inertia * (J[b] * xv));
  }
  for (int i = 0; i < mb->getNumLinks(); ++i) {
    const int o = 6 + mb->getLink(i).m_dofOffset;
    rhs.segment<3>(o) -= A[i] * xv.segment<3>(o);
  }
  const std::vector<double> back = c.BulletMinv(std::vector<double>(rhs.data(), rhs.data() + n));
  const double scale = MaxAbs(x);
  ASSERT_GT(scale, 0);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(back[i] + y[i], x[i], kRelTol * scale) << "dof " << i;
  // BodyDelta is J_b x in motion too
  for (int link = -1; link < mb->getNumLinks(); ++link)
    EXPECT_LT((solver.BodyDelta(link) - J[link + 1] * xv).norm(), kRelTol * scale + 1e-15) << "body " << link;
}

// A fixed joint between two spherical ones (PrepareMotion's other branch: the child's COM as a point
// of the parent, c_r only), a free and a fixed base, against Bullet's update as above (they agree
// to ~2e-16). A revolute joint is not modelled: rejected.
TEST(ArticulatedSolveMotion, AFixedJointEqualsBulletsVelocityUpdate) {
  for (bool fixed_base : {true, false}) {
    btMultiBody mb(3, 0.01, btVector3(1e-5, 2e-5, 3e-5), fixed_base, false);
    const btQuaternion id(0, 0, 0, 1);
    mb.setupSpherical(0, 0.02, btVector3(2e-5, 3e-5, 4e-5), -1, id, btVector3(0.05, 0, 0), btVector3(0.05, 0.01, 0),
                      true);
    mb.setupFixed(1, 0.03, btVector3(3e-5, 1e-5, 2e-5), 0, btQuaternion(btVector3(1, 2, 3).normalized(), 0.4),
                  btVector3(0.05, 0.02, -0.01), btVector3(0.03, 0, 0.02), true);
    mb.setupSpherical(2, 0.02, btVector3(2e-5, 2e-5, 1e-5), 1, id, btVector3(0.04, 0, 0), btVector3(0.05, 0, 0), true);
    mb.finalizeMultiDof();
    mb.setLinearDamping(0);
    mb.setAngularDamping(0);
    mb.setMaxCoordinateVelocity(1e6);
    ASSERT_TRUE(ArticulatedSolver::CanSolveMotion(mb));
    const btQuaternion q0(btVector3(1, 0, 1).normalized(), 0.3), q2(btVector3(0, 1, 1).normalized(), -0.5);
    const btScalar a0[4] = {q0.x(), q0.y(), q0.z(), q0.w()}, a2[4] = {q2.x(), q2.y(), q2.z(), q2.w()};
    mb.setJointPosMultiDof(0, a0);
    mb.setJointPosMultiDof(2, a2);
    mb.setBaseWorldTransform(btTransform(btQuaternion(btVector3(0, 0, 1), 0.7), btVector3(0.1, 0.2, 0.3)));
    const btScalar w0[3] = {2, -3, 1}, w2[3] = {-1, 2, 3};
    mb.setJointVelMultiDof(0, w0);
    mb.setJointVelMultiDof(2, w2);
    if (!fixed_base) {
      mb.setBaseOmega(btVector3(1, -2, 0.5));
      mb.setBaseVel(btVector3(0.1, 0, -0.2));
    }
    mb.addLinkForce(1, btVector3(0.01, -0.02, 0.005));
    mb.addLinkTorque(1, btVector3(1e-4, 0, -2e-4));
    btAlignedObjectArray<btQuaternion> sq;
    btAlignedObjectArray<btVector3> sm;
    mb.forwardKinematics(sq, sm);
    const int n = 6 + mb.getNumDofs();
    const double h = 1e-3;
    std::vector<Eigen::Matrix<double, 6, 1>> vel, wr(4);
    BodyVelocities(mb, &vel);
    wr[0] << ToEigen(mb.getBaseTorque()), ToEigen(mb.getBaseForce());
    for (int i = 0; i < 3; ++i) wr[i + 1] << ToEigen(mb.getLinkTorque(i)), ToEigen(mb.getLinkForce(i));
    ArticulatedSolver solver;
    solver.Prepare(mb, {});
    solver.PrepareMotion({&vel, &wr, h});
    std::vector<double> tau(n, 0.0), x(n);
    solver.Solve(tau.data(), x.data());
    std::vector<double> v0(mb.getVelocityVector(), mb.getVelocityVector() + n);
    btAlignedObjectArray<btScalar> r;
    btAlignedObjectArray<btVector3> v;
    btAlignedObjectArray<btMatrix3x3> m;
    mb.computeAccelerationsArticulatedBodyAlgorithmMultiDof(h, r, v, m, false, false, false);
    double scale = 0, err = 0;
    for (int i = 0; i < n; ++i) {
      const double ref = mb.getVelocityVector()[i] - v0[i];
      scale = std::max(scale, std::abs(ref));
      err = std::max(err, std::abs(ref - x[i]));
    }
    EXPECT_LT(err, kRelTol * scale) << (fixed_base ? "fixed base" : "free base");
  }
}


TEST(ArticulatedSolveMotion, RejectsJointsItDoesNotModel) {
  btMultiBody mb(2, 0.01, btVector3(1e-5, 2e-5, 3e-5), true, false);
  const btQuaternion id(0, 0, 0, 1);
  mb.setupSpherical(0, 0.02, btVector3(2e-5, 3e-5, 4e-5), -1, id, btVector3(0.05, 0, 0), btVector3(0.05, 0, 0), true);
  mb.setupRevolute(1, 0.02, btVector3(2e-5, 2e-5, 1e-5), 0, id, btVector3(0, 0, 1), btVector3(0.05, 0, 0),
                   btVector3(0.05, 0, 0), true);
  mb.finalizeMultiDof();
  btAlignedObjectArray<btQuaternion> sq;
  btAlignedObjectArray<btVector3> sm;
  mb.forwardKinematics(sq, sm);
  EXPECT_FALSE(ArticulatedSolver::CanSolveMotion(mb));
  std::vector<Eigen::Matrix<double, 6, 1>> vel(3, Eigen::Matrix<double, 6, 1>::Zero()), wr = vel;
  ArticulatedSolver solver;
  solver.Prepare(mb, {});
  EXPECT_THROW(solver.PrepareMotion({&vel, &wr, 1e-3}), std::logic_error);
}

INSTANTIATE_TEST_SUITE_P(Root, ArticulatedSolve, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "Clamped" : "Free"; });

}  // namespace
}  // namespace capsim::tether
