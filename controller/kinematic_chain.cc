// Forward kinematics and the geometric Jacobian of a serial chain of revolute joints.
//
// Link i's pose is the product X_WLi = X_WA * prod_{k<=i} X_PJk * Rot(axis_Jk, q_k): the joint
// frame Jk sits at the fixed transform X_PJk in the parent link, and the child link turns about
// axis_Jk (expressed in Jk, hence also in the child frame, which equals Jk at q_k = 0). Geometric
// Jacobian of a point Eo on the last body (Siciliano et al., Robotics, eq. 3.30): for revolute
// joint k with world axis z_k through the world point p_k,
//   column k = [ z_k x (p_Eo - p_k) ;  z_k ]   ([v_WEo; omega_WE], both expressed in W).
// No allocation beyond the returned objects; a q of the wrong size is a caller bug (abort).
#include "controller/kinematic_chain.h"

#include <cstdio>
#include <cstdlib>

#include "controller/epm_kinematics_rt.h"

namespace capsim::controller {
namespace {

void DemandSize(const KinematicChain& chain, const Eigen::VectorXd& q, const char* where) {
  if (q.size() != chain.dof()) {
    std::fprintf(stderr, "capsim: %s: q has %d entries, the chain has %d joints\n", where,
                 static_cast<int>(q.size()), chain.dof());
    std::abort();
  }
}

// X_PC = X_PJ * Rot(axis_J, q): parent link to child link at joint angle q (rad).
Eigen::Isometry3d JointTransform(const RevoluteJoint& joint, double q) {
  Eigen::Isometry3d X_PC = joint.X_PJ;
  X_PC.rotate(Eigen::AngleAxisd(q, joint.axis_J));
  return X_PC;
}

// X_WLn, the last link's pose (the base when the chain has no joints).
Eigen::Isometry3d CalcLastLinkPose(const KinematicChain& chain, const Eigen::VectorXd& q) {
  Eigen::Isometry3d X_WL = chain.X_WA;
  for (int i = 0; i < chain.dof(); ++i) X_WL = X_WL * JointTransform(chain.joints[i], q[i]);
  return X_WL;
}

}  // namespace

std::vector<Eigen::Isometry3d> CalcLinkPoses(const KinematicChain& chain,
                                             const Eigen::VectorXd& q) {
  DemandSize(chain, q, "CalcLinkPoses");
  std::vector<Eigen::Isometry3d> X_WL(chain.joints.size());
  Eigen::Isometry3d X_WP = chain.X_WA;
  for (int i = 0; i < chain.dof(); ++i) {
    X_WP = X_WP * JointTransform(chain.joints[i], q[i]);
    X_WL[i] = X_WP;
  }
  return X_WL;
}

Eigen::Isometry3d CalcFlangePose(const KinematicChain& chain, const Eigen::VectorXd& q) {
  DemandSize(chain, q, "CalcFlangePose");
  return CalcLastLinkPose(chain, q) * chain.X_LnT;
}

Eigen::Isometry3d CalcEpmPose(const KinematicChain& chain, const Eigen::VectorXd& q) {
  DemandSize(chain, q, "CalcEpmPose");
  return CalcLastLinkPose(chain, q) * chain.X_LnT * chain.X_TE;
}

// The real-time loop's allocation-free form computes it (epm_kinematics_rt.cc); this one only
// allocates the result.
Eigen::MatrixXd CalcEpmJacobian(const KinematicChain& chain, const Eigen::VectorXd& q) {
  DemandSize(chain, q, "CalcEpmJacobian");
  Eigen::MatrixXd J(6, chain.dof());
  Eigen::Isometry3d X_WE;
  CalcEpmPoseAndJacobianInPlace(chain, q, &X_WE, J);
  return J;
}

}  // namespace capsim::controller
