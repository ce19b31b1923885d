// Elastic spherical joints: implicit soft rows or explicit torques. Derivation in joint_springs.h.
#include "tether/joint_springs.h"
#include "common/skew.h"
#include "tether/bullet_convert.h"

#include <cmath>
#include <limits>

#include <bullet/BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>  // BT_USE_VIRTUAL_CLEARFORCES_AND_GRAVITY
#include <bullet/BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

namespace capsim::tether {
Eigen::Vector3d JointRotationVector(const btScalar* q) {
  double x = q[0], y = q[1], z = q[2], w = q[3];
  if (w < 0) {  // same rotation, shortest angle
    x = -x, y = -y, z = -z, w = -w;
  }
  const double s = std::sqrt(x * x + y * y + z * z);
  // theta = 2 atan2(s, w) along the axis; 2 atan2(s, w) / s -> 2 / w as s -> 0.
  const double scale = s > 1e-12 ? 2 * std::atan2(s, w) / s : 2 / w;
  return Eigen::Vector3d(x, y, z) * scale;
}

Eigen::Matrix3d InverseRightJacobian(const Eigen::Vector3d& theta) {
  const double a = theta.norm();
  const Eigen::Matrix3d S = Skew(theta);
  // coefficient of [theta]x^2; its series 1/12 + a^2/720 below 1e-4 rad avoids the 0/0.
  const double c = a > 1e-4 ? 1 / (a * a) - (1 + std::cos(a)) / (2 * a * std::sin(a))
                            : 1.0 / 12 + a * a / 720;
  return Eigen::Matrix3d::Identity() + 0.5 * S + c * S * S;
}

JointSprings::JointSprings(btMultiBody* body, std::vector<ElasticJoint> joints, SpringMode mode)
    : btMultiBodyConstraint(body, nullptr, -1, -1, 3 * static_cast<int>(joints.size()), false,
                            MAX_MULTIBODY_CONSTRAINT_TYPE),
      joints_(std::move(joints)),
      mode_(mode) {
  finalizeMultiDof();
}

void JointSprings::finalizeMultiDof() {
  // Bullet's allocateJacobiansMultiDof() keeps a dense Jacobian per row in m_data, rows x (6 +
  // dofs): 3N x 3N for N joints, 290 MB at 2000 links, though these rows build their Jacobians in
  // jacobian_ and never read those. Only the per-row applied impulse and position are kept (the
  // base class's layout: impulses at [0, rows), positions from m_posOffset).
  updateJacobianSizes();
  m_posOffset = m_numRows;
  m_data.resize(2 * m_numRows);
  for (int r = 0; r < getNumRows(); ++r) internalSetAppliedImpulse(r, 0);
  jacobian_.assign(6 + m_bodyA->getNumDofs(), 0);
  m_numDofsFinalized = m_jacSizeBoth;
}

int JointSprings::getIslandIdA() const {
  if (m_bodyA->getBaseCollider()) return m_bodyA->getBaseCollider()->getIslandTag();
  for (int i = 0; i < m_bodyA->getNumLinks(); ++i) {
    if (m_bodyA->getLink(i).m_collider) return m_bodyA->getLink(i).m_collider->getIslandTag();
  }
  return -1;
}

int JointSprings::getIslandIdB() const { return getIslandIdA(); }

void JointSprings::ApplyExplicitTorques() {
  if (mode_ != SpringMode::kExplicit) return;
  for (const ElasticJoint& j : joints_) {
    const Eigen::Vector3d theta = JointRotationVector(m_bodyA->getJointPosMultiDof(j.link));
    const btScalar* w = m_bodyA->getJointVelMultiDof(j.link);
    const Eigen::Matrix3d Jinv = InverseRightJacobian(theta);
    const Eigen::Vector3d theta_dot = Jinv * Eigen::Vector3d(w[0], w[1], w[2]);
    const Eigen::Vector3d tau =
        -Jinv.transpose() * (j.stiffness.cwiseProduct(theta) + j.damping.cwiseProduct(theta_dot));
    for (int k = 0; k < 3; ++k) m_bodyA->addJointTorqueMultiDof(j.link, k, tau[k]);
  }
}

void JointSprings::ApplyImplicitStep(double h) {
  if (mode_ != SpringMode::kImplicit || !(h > 0)) return;
  SolveStep(h, false);
}

bool JointSprings::CanApplyWholeStep() const {
  if (mode_ != SpringMode::kImplicit || m_bodyA->getBaseCollider()) return false;
  // Bullet settings its pass honours and the whole step does not model (the tether builder sets
  // none of them): its own velocity damping, no gyroscopic term, RK4, joint feedback
  if (m_bodyA->getLinearDamping() != 0 || m_bodyA->getAngularDamping() != 0 || !m_bodyA->getUseGyroTerm() ||
      m_bodyA->isUsingRK4Integration() || m_bodyA->internalNeedsJointFeedback())
    return false;
  for (int i = 0; i < m_bodyA->getNumLinks(); ++i)
    if (m_bodyA->getLink(i).m_collider) return false;
  if (solvable_motion_ < 0)
    solvable_motion_ = ArticulatedSolver::CanSolveMotion(*m_bodyA) ? 1 : 0;
  return solvable_motion_ == 1;
}

// the applied forces include the weights only if Bullet adds gravity before solveExternalForces
#ifndef BT_USE_VIRTUAL_CLEARFORCES_AND_GRAVITY
#error "JointSprings::ApplyWholeStep expects gravity in the link forces (btMultiBodyDynamicsWorld::applyGravity)"
#endif

void JointSprings::ApplyWholeStep(double h) {
  if (!(h > 0)) return;
  SolveStep(h, true);
}

void JointSprings::SolveStep(double h, bool whole) {
  const int ndof = 6 + m_bodyA->getNumDofs();
  const int n = m_bodyA->getNumLinks();
  tau_.assign(ndof, 0);
  dv_.assign(ndof, 0);
  armature_.assign(n, Eigen::Matrix3d::Zero());
  const btScalar* velocity = m_bodyA->getVelocityVector();  // v_free, or v for the whole step
  for (const ElasticJoint& j : joints_) {
    const int offset = 6 + m_bodyA->getLink(j.link).m_dofOffset;
    const Eigen::Vector3d theta = JointRotationVector(m_bodyA->getJointPosMultiDof(j.link));
    const Eigen::Matrix3d J = InverseRightJacobian(theta);
    const Eigen::Vector3d omega(velocity[offset], velocity[offset + 1], velocity[offset + 2]);
    const Eigen::Vector3d ch = j.damping + h * j.stiffness;  // C + h K per axis
    const Eigen::Vector3d tau =
        -J.transpose() * (j.stiffness.cwiseProduct(theta) + ch.cwiseProduct(J * omega));
    armature_[j.link] = h * J.transpose() * ch.asDiagonal() * J;
    for (int k = 0; k < 3; ++k) tau_[offset + k] = h * tau[k];
  }
  ArticulatedSolver::Motion motion;
  if (whole) {
    // what Bullet's pass would have applied: the joint torques, and per body its applied wrench
    // (torque about the COM, force; the weight included), world axes
    for (int i = 0; i < n; ++i) {
      const btScalar* t = m_bodyA->getJointTorqueMultiDof(i);
      const int offset = 6 + m_bodyA->getLink(i).m_dofOffset;
      for (int k = 0; k < m_bodyA->getLink(i).m_dofCount; ++k) tau_[offset + k] += h * t[k];
    }
    wrenches_.resize(n + 1);
    wrenches_[0] << ToEigen(m_bodyA->getBaseTorque()), ToEigen(m_bodyA->getBaseForce());
    for (int i = 0; i < n; ++i)
      wrenches_[i + 1] << ToEigen(m_bodyA->getLinkTorque(i)), ToEigen(m_bodyA->getLinkForce(i));
    motion.wrenches = &wrenches_;
    motion.h = h;
  }
  if (!contacts_) {
    solver_.Prepare(*m_bodyA, armature_);
    if (whole) {
      BodyVelocities(*m_bodyA, &velocities_);
      motion.velocities = &velocities_;
      solver_.PrepareMotion(motion);
    }
    solver_.Solve(tau_.data(), dv_.data());
  } else {
    // springs and contacts in one backward-Euler solve; a contact that starts or stops sliding
    // changes the load, so solve again (each pass O(links); soft_contacts.h)
    if (whole) {
      // for the speculative contacts, each body's acceleration under its own applied wrench
      // (I^-1 torque, force / m: the unconstrained step's, up to the coupling through the joints,
      // which v_free had: with light links behind the capsule a close, slightly larger estimate)
      free_acceleration_.resize(n + 1);
      for (int b = 0; b <= n; ++b) {
        free_acceleration_[b].setZero();
        const bool base = b == 0;
        if (base && m_bodyA->hasFixedBase()) continue;
        const double mass = base ? m_bodyA->getBaseMass() : m_bodyA->getLinkMass(b - 1);
        const Eigen::Vector3d I = ToEigen(base ? m_bodyA->getBaseInertia() : m_bodyA->getLinkInertia(b - 1));
        if (!(mass > 0) || !(I.minCoeff() > 0)) continue;
        const Eigen::Matrix3d R = ToEigenRotation(base ? m_bodyA->getBaseWorldTransform()
                                                       : m_bodyA->getLink(b - 1).m_cachedWorldTransform);
        free_acceleration_[b].head<3>() = R * (R.transpose() * wrenches_[b].head<3>()).cwiseQuotient(I);
        free_acceleration_[b].tail<3>() = wrenches_[b].tail<3>() / mass;
      }
    }
    contacts_->Begin(*m_bodyA, h, whole ? &free_acceleration_ : nullptr);
    solver_.Prepare(*m_bodyA, armature_);  // the pose is the same for every pass
    if (whole) {
      motion.velocities = &contacts_->body_velocities();
      solver_.PrepareMotion(motion);
    }
    do {
      loads_.assign(n + 1, BodyLoad{});
      contacts_->AddLoads(&loads_);
      solver_.Solve(tau_.data(), dv_.data(), &loads_);
    } while (contacts_->Update(solver_));
    contacts_->Commit(solver_);
  }
  m_bodyA->applyDeltaVeeMultiDof(dv_.data(), 1);
}

double JointSprings::ElasticEnergy() const {
  double energy = 0;
  for (const ElasticJoint& j : joints_) {
    const Eigen::Vector3d theta = JointRotationVector(m_bodyA->getJointPosMultiDof(j.link));
    energy += 0.5 * theta.dot(j.stiffness.cwiseProduct(theta));
  }
  return energy;
}

void JointSprings::createConstraintRows(btMultiBodyConstraintArray& rows,
                                        btMultiBodyJacobianData& data,
                                        const btContactSolverInfo& info) {
  if (mode_ != SpringMode::kImplicitRows) return;
  const double h = info.m_timeStep;
  const int ndof = 6 + m_bodyA->getNumDofs();
  if (static_cast<int>(jacobian_.size()) != ndof) jacobian_.assign(ndof, 0);
  const btVector3 zero(0, 0, 0);
  const btScalar* velocity = m_bodyA->getVelocityVector();
  const btScalar inf = std::numeric_limits<btScalar>::infinity();

  for (size_t jj = 0; jj < joints_.size(); ++jj) {
    const ElasticJoint& joint = joints_[jj];
    const int offset = 6 + m_bodyA->getLink(joint.link).m_dofOffset;
    const Eigen::Vector3d theta = JointRotationVector(m_bodyA->getJointPosMultiDof(joint.link));
    const Eigen::Matrix3d Jinv = InverseRightJacobian(theta);
    for (int r = 0; r < 3; ++r) {
      const int row_index = 3 * static_cast<int>(jj) + r;
      const double K = joint.stiffness[r], C = joint.damping[r];
      const double denom = h * K + C;
      if (!(denom > 0)) {
        internalSetAppliedImpulse(row_index, 0);
        continue;
      }
      for (int k = 0; k < 3; ++k) jacobian_[offset + k] = Jinv(r, k);
      btMultiBodySolverConstraint& row = rows.expandNonInitializing();
      fillMultiBodyConstraint(row, data, jacobian_.data(), nullptr, zero, zero, zero, zero, 0, info,
                              -inf, inf);
      for (int k = 0; k < 3; ++k) jacobian_[offset + k] = 0;
      // A = J M^-1 J^T from the fill; a joint with inertia always has A > 0.
      if (!(row.m_jacDiagABInv > 0)) {
        row.m_jacDiagABInv = 0;
        row.m_rhs = 0;
        row.m_cfm = 0;
        continue;
      }
      const double A = 1 / row.m_jacDiagABInv;
      const double cfm = 1 / (h * denom);
      const double rhs = -K * theta[r] / denom;
      double v0 = 0;
      for (int k = 0; k < 3; ++k) v0 += Jinv(r, k) * velocity[offset + k];
      const double D = 1 / (A + cfm);
      row.m_jacDiagABInv = D;
      row.m_rhs = (rhs - v0) * D;
      row.m_cfm = cfm * D;
      row.m_rhsPenetration = 0;
      row.m_lowerLimit = -inf;
      row.m_upperLimit = inf;
      row.m_orgConstraint = this;
      row.m_orgDofIndex = row_index;
      row.m_appliedImpulse = 0;
    }
  }
}

}  // namespace capsim::tether
