#pragma once
// A serial arm as plain data: what the controller needs of the URDF, without urdfdom or Bullet.
// Built by sim/chain_loader (urdfdom) in both the simulator and the hardware build.
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace capsim::controller {

// One revolute joint. Frames: parent link frame P, joint frame J (= child link frame at q = 0).
struct RevoluteJoint {
  std::string name;
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();  // fixed transform parent link -> joint (m)
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitZ();        // rotation axis in J, unit
  double lower = 0;          // position limit, rad
  double upper = 0;          // position limit, rad
  double max_velocity = 0;   // speed limit, rad/s (> 0)
};

struct KinematicChain {
  Eigen::Isometry3d X_WA = Eigen::Isometry3d::Identity();  // arm base in world
  std::vector<RevoluteJoint> joints;                       // base to flange order
  Eigen::Isometry3d X_LnT = Eigen::Isometry3d::Identity(); // last link -> tool flange T
  Eigen::Isometry3d X_TE = Eigen::Isometry3d::Identity();  // flange -> EPM centre frame E (Ez = ma)
  int dof() const { return static_cast<int>(joints.size()); }
};

// World poses of every link frame L1..Ln (index i = child of joint i), q in rad.
std::vector<Eigen::Isometry3d> CalcLinkPoses(const KinematicChain& chain, const Eigen::VectorXd& q);
// X_WT (flange) and X_WE (EPM centre) at q.
Eigen::Isometry3d CalcFlangePose(const KinematicChain& chain, const Eigen::VectorXd& q);
Eigen::Isometry3d CalcEpmPose(const KinematicChain& chain, const Eigen::VectorXd& q);
// Geometric Jacobian of the EPM centre: [v_WEo; omega_WE] = J q_dot, both in W, 6 x n.
Eigen::MatrixXd CalcEpmJacobian(const KinematicChain& chain, const Eigen::VectorXd& q);

}  // namespace capsim::controller
