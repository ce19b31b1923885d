#pragma once
// Actuator Jacobians of the magnetic controller (paper eqs. 15-22; docs/controller.md).
//   J_A  (6 x n): [p_a_dot; ma_hat_dot] = J_A q_dot, J_A = blkdiag(I, S(ma_hat)^T) J_R      (eq. 16)
//   J_FA (6 x n): EPM-induced wrench rate, J_FA = J_F [[-I, 0], [0, I], [0, 0]] J_A          (eq. 21)
//   w_dot = J_FA q_dot + J_F [p_c_dot; 0; mc_hat_dot]                                       (eq. 22)
// World frame W throughout; J_R is the geometric Jacobian of the EPM centre [v_WEo; omega_WE]
// (controller/kinematic_chain.h). Rows of every wrench quantity: force (N) then torque (N m).
// Pure functions on caller-owned storage: no allocation, no throw; sizes are the caller's contract.
#include <Eigen/Core>

#include "common/skew.h"
#include "magnetics/wrench.h"

namespace capsim::controller {

// Largest arm the allocation-free controller types hold.
inline constexpr int kMaxDof = 12;

// 6 x n with n <= kMaxDof, stored inline (no heap).
using TaskJacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::ColMajor, 6, kMaxDof>;
// n-vector with n <= kMaxDof, stored inline.
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxDof, 1>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// S(a) b = a x b (eq. 17): Skew, common/skew.h.

// J_A from J_R (6 x n, rows [v; omega]) and the EPM magnetization direction ma_hat (unit, W).
// J_A has rank <= 5: spinning the EPM about ma_hat changes neither p_a nor ma_hat.
//   J_A: 6 x n output, same n as J_R (m/rad rows 0-2, 1/rad rows 3-5).
void CalcActuatorJacobian(const Eigen::Ref<const Eigen::MatrixXd>& J_R,
                          const Eigen::Vector3d& ma_hat, Eigen::Ref<Eigen::MatrixXd> J_A);

// J_FA from J_F (6 x 9, columns d/dp, d/dma_hat, d/dmc_hat with p = p_c - p_a) and J_A.
// The EPM moves p by -p_a_dot, hence the -I block.  J_FA: 6 x n output (N/rad, N m/rad).
void CalcForceActuatorJacobian(const magnetics::WrenchJacobian& J_F,
                               const Eigen::Ref<const Eigen::MatrixXd>& J_A,
                               Eigen::Ref<Eigen::MatrixXd> J_FA);

// Wrench rate caused by the capsule's own motion, J_F [p_c_dot; 0; mc_hat_dot] (eq. 22).
//   p_c_dot: capsule magnet velocity, m/s, W;  mc_hat_dot: heading rate, 1/s, W.
Vector6d CalcCapsuleMotionWrenchRate(const magnetics::WrenchJacobian& J_F,
                                     const Eigen::Vector3d& p_c_dot,
                                     const Eigen::Vector3d& mc_hat_dot);

}  // namespace capsim::controller
