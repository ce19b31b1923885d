#pragma once
// The arm as a fixed-base btMultiBody built from a KinematicChain (revolute joints), driven as an
// industrial position servo modeled kinematically: each step the joint positions move toward the
// streamed targets by at most the joint speed limit times the step, and the joint velocities are
// set to that rate. The arm carries no colliders (it never touches the tether or capsule) and is not
// integrated by the dynamics world, so its state is exactly the servo's; the multibody gives the
// link poses (forward kinematics) and the flange frame that carries the EPM.
//
// Frames: link frame Li is the URDF child frame of joint i; Bullet's link frame is the COM frame
// Ccm_i (origin at the COM, axes of Li); the base frame is the arm base A at X_WA.
#include <memory>
#include <vector>

#include <Eigen/Geometry>
#include <bullet/BulletDynamics/Featherstone/btMultiBody.h>

#include "controller/kinematic_chain.h"

namespace capsim::sim {

struct ArmLinkInertial {
  double mass = 1.0;                                          // kg
  Eigen::Vector3d p_LiCcm_Li = Eigen::Vector3d::Zero();       // COM in the link frame, m
  Eigen::Vector3d principal_inertia = Eigen::Vector3d::Constant(1e-3);  // about the COM, in Li axes, kg m^2
};

class ArmBody {
 public:
  // inertials: one per joint (empty: 1 kg, 1e-3 kg m^2; the kinematic servo does not use them).
  ArmBody(const controller::KinematicChain& chain, std::vector<ArmLinkInertial> inertials,
          const Eigen::VectorXd& q0, const Eigen::VectorXd& speed_limits);

  int dof() const { return chain_.dof(); }
  const controller::KinematicChain& chain() const { return chain_; }
  const Eigen::VectorXd& q() const { return q_; }
  const Eigen::VectorXd& qd() const { return qd_; }
  const Eigen::VectorXd& speed_limits() const { return speed_limits_; }  // rad/s

  // One servo step of h seconds toward q_target (clamped to the joint limits).
  void ServoStep(const Eigen::VectorXd& q_target, double h);
  // X_WLi of link i (0-based) and of the EPM centre frame E, from the multibody.
  Eigen::Isometry3d LinkPose(int i) const;
  Eigen::Isometry3d EpmPose() const;
  btMultiBody* multibody() const { return body_.get(); }

 private:
  void UpdateKinematics();

  controller::KinematicChain chain_;
  std::vector<ArmLinkInertial> inertials_;
  Eigen::VectorXd q_, qd_, speed_limits_;
  std::unique_ptr<btMultiBody> body_;
};

}  // namespace capsim::sim
