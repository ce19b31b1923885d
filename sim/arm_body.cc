// Kinematic position servo on a fixed-base btMultiBody arm (see arm_body.h).
//
// Bullet revolute joint i (btMultiBody::setupRevolute) between parent COM frame P and child COM
// frame Ccm_i: rotParentToThis = R_Ccm_i,P at q = 0, the axis in the child frame, the pivot offset
// from the parent COM in P and the pivot-to-COM offset in the child. With the child COM frame's
// axes equal to the link frame Li: R_P,Li = R_P,L(i-1) R_PJ (the URDF joint origin), the pivot is
// the Li origin, and the joint rotates Li about axis_J (Bullet applies it in the child frame).
#include "sim/arm_body.h"

#include <algorithm>

#include "tether/bullet_convert.h"

namespace capsim::sim {

ArmBody::ArmBody(const controller::KinematicChain& chain, std::vector<ArmLinkInertial> inertials,
                 const Eigen::VectorXd& q0, const Eigen::VectorXd& speed_limits)
    : chain_(chain), inertials_(std::move(inertials)), q_(q0), qd_(Eigen::VectorXd::Zero(q0.size())),
      speed_limits_(speed_limits) {
  const int n = chain_.dof();
  if (static_cast<int>(inertials_.size()) != n) inertials_.assign(n, ArmLinkInertial{});
  body_ = std::make_unique<btMultiBody>(n, 0.0, btVector3(0, 0, 0), true, false);
  body_->setBaseWorldTransform(ToBullet(chain_.X_WA));
  Eigen::Vector3d p_parent_com = Eigen::Vector3d::Zero();  // parent COM in the parent link frame
  for (int i = 0; i < n; ++i) {
    const controller::RevoluteJoint& joint = chain_.joints[i];
    const ArmLinkInertial& in = inertials_[i];
    // parent COM frame has the parent link's axes: R_P,Li = R_PJ at q = 0.
    const Eigen::Matrix3d R_PLi = joint.X_PJ.linear();
    const Eigen::Vector3d pivot_in_parent = joint.X_PJ.translation() - p_parent_com;
    body_->setupRevolute(i, in.mass, ToBullet(in.principal_inertia), i - 1,
                         ToBullet(Eigen::Quaterniond(R_PLi.transpose())), ToBullet(joint.axis_J),
                         ToBullet(pivot_in_parent), ToBullet(in.p_LiCcm_Li), true);
    p_parent_com = in.p_LiCcm_Li;
  }
  body_->finalizeMultiDof();
  body_->setCanSleep(false);
  body_->setLinearDamping(0);
  body_->setAngularDamping(0);
  UpdateKinematics();
}

void ArmBody::ServoStep(const Eigen::VectorXd& q_target, double h) {
  for (int i = 0; i < dof(); ++i) {
    const controller::RevoluteJoint& joint = chain_.joints[i];
    const double target = std::clamp(q_target[i], joint.lower, joint.upper);
    const double max_move = speed_limits_[i] * h;
    const double move = std::clamp(target - q_[i], -max_move, max_move);
    q_[i] += move;
    qd_[i] = move / h;
  }
  UpdateKinematics();
}

void ArmBody::UpdateKinematics() {
  for (int i = 0; i < dof(); ++i) {
    body_->setJointPos(i, q_[i]);
    body_->setJointVel(i, qd_[i]);
  }
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
  body_->forwardKinematics(scratch_q, scratch_m);
}

Eigen::Isometry3d ArmBody::LinkPose(int i) const {
  // Bullet caches the COM frame X_W,Ccm_i; the link frame is offset by -p_LiCcm in the same axes.
  const Eigen::Isometry3d X_WCcm = ToEigen(body_->getLink(i).m_cachedWorldTransform);
  Eigen::Isometry3d X_CcmLi = Eigen::Isometry3d::Identity();
  X_CcmLi.translation() = -inertials_[i].p_LiCcm_Li;
  return X_WCcm * X_CcmLi;
}

Eigen::Isometry3d ArmBody::EpmPose() const {
  if (dof() == 0) return chain_.X_WA * chain_.X_LnT * chain_.X_TE;
  return LinkPose(dof() - 1) * chain_.X_LnT * chain_.X_TE;
}

}  // namespace capsim::sim
