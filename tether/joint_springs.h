#pragma once
// Elastic spherical joints of a btMultiBody: per-axis spring-damper moments on a set of spherical
// joints, integrated by backward Euler in the articulated-body pass (default), as implicit
// constraint rows, or as explicit joint torques.
//
// Joint coordinates (Bullet 3.24): a spherical joint stores the rotation R(q) of the child relative
// to its rest frame, and its velocity dofs are the child's angular velocity omega relative to the
// parent, in the child frame, so R' = R [omega]x.
// With theta = log(R) (rotation vector) the elastic energy is U = 1/2 sum_r K_r theta_r^2 and
// theta' = Jr^-1(theta) omega, with the inverse right Jacobian of SO(3)
//   Jr^-1 = I + [theta]x / 2 + (1 / |theta|^2 - (1 + cos|theta|) / (2 |theta| sin|theta|)) [theta]x^2.
// The exact generalized moment is tau = -Jr^-T (K theta + C theta'); it reduces to -K theta for an
// isotropic K because Jr^-T theta = theta, but the torsion and bending stiffnesses differ.
//
// Implicit, articulated (the default; backward Euler, linearized): with theta' = J omega, J = Jr^-1,
// the moment at the end of the step is tau(v+) = -J^T (K (theta + h J v+) + C J v+). After Bullet's
// unconstrained velocity update v_free = v + h M^-1 f (gravity, magnet, Coriolis), the spring's
// velocity change dv solves
//   (M + h H) dv = h tau(v_free),   H = J^T (C + h K) J   (one 3x3 block per joint),
// i.e. M (v+ - v) = h (f + tau(v+)) exactly for the linearized spring. M + h H is the mass matrix
// with a joint "armature" h H, so the articulated-body algorithm solves it in O(links)
// (tether/articulated_solve.h), once per step, with no iteration and no solver rows; the contact
// rows then see v_free + dv. Unconditionally stable for any K, C >= 0; its statics are exact
// (at rest tau = -J^T K theta balances the loads). Needs the world to call ApplyImplicitStep
// between the unconstrained update and the constraint solve (tether/tether_world.h).
// Whole step (ApplyWholeStep, the default for a tether without Bullet colliders): tau is affine in
// the velocity at a fixed pose, tau(v_free) = tau(v) - H (v_free - v), so the two stages add up to
// (M + h H)(v+ - v) = h (Q - C v + tau(v)): one solve from v with the motion terms
// (ArticulatedSolver::PrepareMotion) gives the same v+ without Bullet's pass (equal to round-off,
// tests/tether/whole_step_test.cc).
//
// Implicit rows (kept for comparison with the articulated form; backward Euler on the elastic
// coordinate, one row per axis r, row velocity v_r = (Jr^-1 omega)_r): the impulse over the step h
// is lambda = -h (K (theta + h v) + C v), with v the end-of-step velocity. In the solver's soft-row
// form v + cfm lambda = rhs:
//   cfm = 1 / (h (h K + C)),  rhs = -K theta / (h K + C)   (ERP = h K / (h K + C) on -theta / h).
// Bullet's fillMultiBodyConstraint sets cfm = 0, so after it we set m_jacDiagABInv = 1 / (A + cfm),
// m_rhs = (rhs - v0) m_jacDiagABInv and m_cfm = cfm m_jacDiagABInv (the sequential-impulse solver
// iterates delta = m_rhs - m_cfm lambda - m_jacDiagABInv J dv). The rows are warm-started with the
// previous step's impulses: without it a partially converged Gauss-Seidel solve biases the statics.
// Backward Euler is unconditionally stable but dissipates: a mode of frequency w loses energy at the
// rate h w^2 per second. The explicit mode (tau applied as a joint torque, symplectic Euler) is
// energy-conserving but stable only while h w_max < 2 and h C / I stays small.
#include <vector>

#include <Eigen/Core>

#include "tether/articulated_solve.h"
#include "tether/soft_contacts.h"
#include <bullet/BulletDynamics/Featherstone/btMultiBody.h>
#include <bullet/BulletDynamics/Featherstone/btMultiBodyConstraint.h>

namespace capsim::tether {

enum class SpringMode {
  kImplicit,      // backward Euler in the articulated-body pass: O(links), exact, no solver rows
  kImplicitRows,  // constraint rows in Bullet's Gauss-Seidel solver: O(links^2) per iteration
  kExplicit,  // joint torques from the state at the start of the step (no rows, conditionally stable)
};

struct ElasticJoint {
  int link = 0;                                        // multibody link index of the child (spherical joint)
  Eigen::Vector3d stiffness = Eigen::Vector3d::Zero();  // K per child-frame axis, N m / rad
  Eigen::Vector3d damping = Eigen::Vector3d::Zero();    // C per child-frame axis, N m s / rad
};

// theta = log(R(q)) for Bullet's (x, y, z, w) joint quaternion, rad, |theta| <= pi.
Eigen::Vector3d JointRotationVector(const btScalar* quat_xyzw);
// Jr^-1(theta): theta' = Jr^-1 omega (omega in the child frame).
Eigen::Matrix3d InverseRightJacobian(const Eigen::Vector3d& theta);

class JointSprings : public btMultiBodyConstraint {
 public:
  JointSprings(btMultiBody* body, std::vector<ElasticJoint> joints, SpringMode mode);

  SpringMode mode() const { return mode_; }
  const std::vector<ElasticJoint>& joints() const { return joints_; }

  // Explicit mode: add -Jr^-T (K theta + C theta') to the joint torques; call before each step.
  // Other modes: no-op.
  void ApplyExplicitTorques();
  // kImplicit: the backward-Euler velocity change for a step h, applied to the body's velocities;
  // call after the unconstrained velocity update (see above). Other modes: no-op.
  void ApplyImplicitStep(double h);
  // kImplicit, instead of Bullet's own pass and ApplyImplicitStep: the whole velocity update of a
  // step h in one articulated solve, from the velocities at the start of the step: the applied
  // forces, torques and joint torques Bullet holds (gravity among them: Bullet 3.24's
  // btMultiBodyDynamicsWorld adds it in applyGravity, before, and clears them after the step),
  // the Coriolis and gyroscopic terms, the springs and the soft contacts:
  //   (M + h H + contacts) (v+ - v) = h (Q - C v + tau_spring(v)) + contact impulses,
  // which is the two-stage update (v_free, then (M + h H) dv = h tau(v_free)) rearranged, with the
  // same linearization. Only where CanApplyWholeStep (tether/tether_world.h).
  void ApplyWholeStep(double h);
  // kImplicit, a body without Bullet colliders (nothing in Bullet's constraint solver needs its
  // own articulated pass), without Bullet's velocity damping, RK4 or joint feedback, with its
  // gyroscopic term, and with joints the motion solve supports (ArticulatedSolver::CanSolveMotion).
  // The velocity clamp (max coordinate velocity) then applies once, to v+, not also to v_free.
  bool CanApplyWholeStep() const;
  // Elastic energy 1/2 sum K_r theta_r^2, J.
  double ElasticEnergy() const;
  // kImplicit only: soft contacts solved in the same backward-Euler pass (tether/soft_contacts.h);
  // null: none. Not owned.
  void SetSoftContacts(SoftContacts* contacts) { contacts_ = contacts; }

  // btMultiBodyConstraint
  void finalizeMultiDof() override;
  int getIslandIdA() const override;
  int getIslandIdB() const override;
  void createConstraintRows(btMultiBodyConstraintArray& constraintRows,
                            btMultiBodyJacobianData& data,
                            const btContactSolverInfo& infoGlobal) override;
  void debugDraw(class btIDebugDraw*) override {}

 private:
  std::vector<ElasticJoint> joints_;
  SpringMode mode_;
  std::vector<btScalar> jacobian_;  // scratch row, 6 + dofs
  ArticulatedSolver solver_;        // kImplicit
  std::vector<Eigen::Matrix3d> armature_;  // per multibody link, h H
  std::vector<double> tau_, dv_;    // 6 + dofs
  SoftContacts* contacts_ = nullptr;
  std::vector<BodyLoad> loads_;     // per body (link + 1), the contacts' Cartesian loads
  // the one solve of a step; whole: with the body's motion and applied wrenches (else the spring
  // step after Bullet's pass, at v = v_free)
  void SolveStep(double h, bool whole);
  std::vector<Eigen::Matrix<double, 6, 1>> velocities_, wrenches_;  // whole step: per body
  std::vector<Eigen::Matrix<double, 6, 1>> free_acceleration_;        // whole step: per body
  mutable int solvable_motion_ = -1;        // CanSolveMotion for the body, once (-1: not yet checked)
  double last_dt_ = 0;              // s; warm start only while the step size is unchanged
};

}  // namespace capsim::tether
