// Forward kinematics X_WLi = X_WA prod_k X_PJk Rot(axis_Jk, q_k), then the geometric Jacobian of
// the EPM centre Eo: for revolute joint k with world axis z_k through world point p_k,
// column k = [z_k x (p_Eo - p_k); z_k].
#include "controller/epm_kinematics_rt.h"

namespace capsim::controller {

void CalcEpmPoseAndJacobianInPlace(const KinematicChain& chain,
                                   const Eigen::Ref<const Eigen::VectorXd>& q,
                                   Eigen::Isometry3d* X_WE, Eigen::Ref<Eigen::MatrixXd> J_R) {
  const int n = chain.dof();
  Eigen::Isometry3d X_WP = chain.X_WA;
  // joint origins are kept in rows 0..2 until the EPM centre is known
  for (int i = 0; i < n; ++i) {
    const RevoluteJoint& joint = chain.joints[i];
    const Eigen::Isometry3d X_WJ = X_WP * joint.X_PJ;
    J_R.block<3, 1>(3, i) = X_WJ.linear() * joint.axis_J;
    J_R.block<3, 1>(0, i) = X_WJ.translation();
    X_WP = X_WJ;
    X_WP.rotate(Eigen::AngleAxisd(q[i], joint.axis_J));
  }
  *X_WE = X_WP * chain.X_LnT * chain.X_TE;
  const Eigen::Vector3d p_WEo = X_WE->translation();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p_JiEo_W = p_WEo - J_R.block<3, 1>(0, i);
    J_R.block<3, 1>(0, i) = J_R.block<3, 1>(3, i).cross(p_JiEo_W);
  }
}

}  // namespace capsim::controller
