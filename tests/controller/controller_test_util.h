#pragma once
// Shared set-up of the controller tests: the RV-6SDL from docs/robot.md's DH table
// (controller/dh_table.h, no URDF) with the default EPM mount, and a nominal working pose like the
// paper's: capsule on a horizontal barrier, heading +x, EPM 0.12 m above it with its magnetization
// along -x, so the field at the capsule is along +x (aligned with the capsule) and the force
// attracts it upward.
#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "controller/actuator_jacobian.h"
#include "controller/control_loop.h"
#include "controller/dh_table.h"
#include "controller/inverse_kinematics.h"
#include "controller/kinematic_chain.h"
#include "magnetics/wrench.h"

namespace capsim::controller::test {

// Joint angles drawn uniformly within each joint's limits.
inline Eigen::VectorXd RandomQ(const KinematicChain& chain, std::mt19937_64& rng) {
  Eigen::VectorXd q(chain.dof());
  for (int i = 0; i < chain.dof(); ++i) {
    q[i] =
        std::uniform_real_distribution<double>(chain.joints[i].lower, chain.joints[i].upper)(rng);
  }
  return q;
}

// The angle (rad) of the rotation between R1 and R2.
inline double AngleBetween(const Eigen::Matrix3d& R1, const Eigen::Matrix3d& R2) {
  return Eigen::AngleAxisd(R1 * R2.transpose()).angle();
}

inline KinematicChain MakeTestArm() { return MakeChainFromDh(Rv6sdlDhTable(), DefaultEpmMount()); }

struct NominalPose {
  KinematicChain chain;
  Eigen::VectorXd q;                                          // rad
  Eigen::Vector3d p_c = Eigen::Vector3d(0.45, 0.0, 0.05);     // capsule magnet centre, m, W
  Eigen::Vector3d h_c = Eigen::Vector3d::UnitX();             // capsule heading
  Eigen::Vector3d p_a;                                        // EPM centre, m, W
  Eigen::Vector3d ma;                                         // EPM magnetization direction
};

// EPM at p_c + (0, 0, height) with Ez = -x, elbow up. Fails the calling test if IK does not
// converge.
inline NominalPose MakeNominalPose(double height = 0.12) {
  NominalPose pose;
  pose.chain = MakeTestArm();
  EpmTarget target;
  target.p_WEo = pose.p_c + Eigen::Vector3d(0, 0, height);
  target.ez_W = -Eigen::Vector3d::UnitX();
  IkOptions options;
  options.restarts = 8;
  Eigen::VectorXd seed(6);
  seed << 0, 0.3, 1.2, 0, 1.2, 0;
  const IkResult ik = SolveEpmIk(pose.chain, target, seed, options);
  EXPECT_EQ(ik.status, IkStatus::kConverged) << ik.message;
  pose.q = ik.q;
  const Eigen::Isometry3d X_WE = CalcEpmPose(pose.chain, pose.q);
  pose.p_a = X_WE.translation();
  pose.ma = X_WE.linear().col(2);
  return pose;
}

inline Vector6d Stack(const magnetics::Wrench& w) {
  Vector6d v;
  v << w.force, w.torque;
  return v;
}

// Wrench on a fixed capsule (p_c, mc) from the EPM at joint angles q.
inline Vector6d WrenchAtJoints(magnetics::WrenchModel model, const KinematicChain& chain,
                               const Eigen::VectorXd& q, const Eigen::Vector3d& p_c,
                               const Eigen::Vector3d& mc) {
  const Eigen::Isometry3d X_WE = CalcEpmPose(chain, q);
  return Stack(magnetics::CalcWrench(model, magnetics::MagnetPair(), p_c - X_WE.translation(),
                                     X_WE.linear().col(2), mc));
}

// Gains of the order the paper's set-up needs: a 5 mm error asks for 0.1 N/s, a 0.1 rad heading
// error for 5e-3 N m/s; torque rows weighted 100x (the paper favours heading).
inline ControlParams LoopParams(magnetics::WrenchModel model = magnetics::WrenchModel::kDipole) {
  ControlParams p;
  p.model = model;
  p.k_p = 20;
  p.k_o = 0.05;
  p.w_x << 1, 1, 1, 100, 100, 100;
  p.damping.lambda = 0.05;
  p.max_joint_speed = Eigen::VectorXd::Constant(6, 0.5);
  p.filter.position_time_constant = 0.05;
  p.filter.heading_time_constant = 0.05;
  return p;
}

// The desired pose p, h held still (no rates).
inline TrajectorySample DesiredAt(const Eigen::Vector3d& p, const Eigen::Vector3d& h) {
  TrajectorySample s;
  s.p_des = p;
  s.h_des = h;
  return s;
}

inline PoseMeasurement PoseAt(double t, const Eigen::Vector3d& p, const Eigen::Vector3d& h) {
  PoseMeasurement m;
  m.time = t;
  m.p_c = p;
  m.h_c = h;
  return m;
}

}  // namespace capsim::controller::test
