#pragma once
// Allocation-free EPM pose and geometric Jacobian for the real-time loop (Siciliano et al. eq.
// 3.30), into caller storage. controller/kinematic_chain.h's CalcEpmJacobian is this with a newly
// allocated result; the pose is cross-checked against CalcEpmPose in
// tests/controller/actuator_jacobian_test.cc.
#include <Eigen/Geometry>

#include "controller/kinematic_chain.h"

namespace capsim::controller {

// X_WE and J_R = [v_WEo; omega_WE] / q_dot (6 x n, both in W) at q (size n = chain.dof()).
// J_R must already be 6 x n. Never throws or allocates.
void CalcEpmPoseAndJacobianInPlace(const KinematicChain& chain,
                                   const Eigen::Ref<const Eigen::VectorXd>& q,
                                   Eigen::Isometry3d* X_WE, Eigen::Ref<Eigen::MatrixXd> J_R);

}  // namespace capsim::controller
