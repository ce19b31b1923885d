// Actuator Jacobians, eqs. (16), (21), (22).
//
// The EPM centre moves with v_a and rotates with omega_a ([v_a; omega_a] = J_R q_dot). Its
// magnetization direction is a unit vector carried by the body, so d(ma_hat)/dt = omega_a x ma_hat
// = -S(ma_hat) omega_a = S(ma_hat)^T omega_a; stacking gives J_A = blkdiag(I, S(ma_hat)^T) J_R.
// The wrench depends on p = p_c - p_a, ma_hat and mc_hat. With the capsule held fixed,
// dp/dt = -p_a_dot, so w_dot = -J_F[:, p] p_a_dot + J_F[:, ma] ma_hat_dot = J_FA q_dot.
#include "controller/actuator_jacobian.h"

namespace capsim::controller {

void CalcActuatorJacobian(const Eigen::Ref<const Eigen::MatrixXd>& J_R,
                          const Eigen::Vector3d& ma_hat, Eigen::Ref<Eigen::MatrixXd> J_A) {
  J_A.topRows<3>() = J_R.topRows<3>();
  J_A.bottomRows<3>().noalias() = Skew(ma_hat).transpose() * J_R.bottomRows<3>();
}

void CalcForceActuatorJacobian(const magnetics::WrenchJacobian& J_F,
                               const Eigen::Ref<const Eigen::MatrixXd>& J_A,
                               Eigen::Ref<Eigen::MatrixXd> J_FA) {
  // the mc_hat columns multiply the zero block: the EPM does not move the capsule magnet
  J_FA.noalias() = -J_F.leftCols<3>() * J_A.topRows<3>();
  J_FA.noalias() += J_F.middleCols<3>(3) * J_A.bottomRows<3>();
}

Vector6d CalcCapsuleMotionWrenchRate(const magnetics::WrenchJacobian& J_F,
                                     const Eigen::Vector3d& p_c_dot,
                                     const Eigen::Vector3d& mc_hat_dot) {
  return J_F.leftCols<3>() * p_c_dot + J_F.rightCols<3>() * mc_hat_dot;
}

}  // namespace capsim::controller
