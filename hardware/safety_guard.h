#pragma once
// The last check between the controller and the arm, independent of the control loop's own
// limits (a bug there must not reach the arm): every joint target step is limited to the joint
// speed limit times the control period, and a step that would raise the magnetic force predicted
// at the capsule above max_force (the force the capsule presses on tissue with) is refused: the
// arm holds its previous target. Steps that lower the force are always allowed, so the guard can
// never trap the arm in an over-force pose.
//
// Tolerance: the control loop scales q_dot to the same speed limits, and its q_cmd += q_dot dt
// rounds; the guard acts only on steps more than 1e-9 (relative) over the limit, so in normal
// operation it changes no bit of the targets (the lock-step test relies on that).
#include <Eigen/Core>

#include "controller/kinematic_chain.h"
#include "magnetics/wrench.h"

namespace capsim::hardware {

struct SafetyLimits {
  Eigen::VectorXd max_joint_speed;  // rad/s per joint, > 0 (size = dof)
  double max_force = 1e300;         // N, > 0
  double dt = 0.01;                 // control period, s
};

struct SafetyResult {
  bool speed_clamped = false;  // at least one joint step was clamped
  bool force_held = false;     // the step was refused (targets = previous)
  double predicted_force = 0;  // |f| at the returned targets, N (0 if the pose is unknown)
  int clamped_joint = -1;      // first clamped joint
};

class SafetyGuard {
 public:
  SafetyGuard(const controller::KinematicChain& chain, const magnetics::MagnetPair& magnets,
              magnetics::WrenchModel model, const SafetyLimits& limits);
  // "" if the limits fit the chain, else a one-line reason naming the option.
  static std::string Validate(const controller::KinematicChain& chain, const SafetyLimits& limits);

  // q_prev: the previous targets; p_c, h_c: the capsule pose estimate (W; non-finite: the force
  // check is skipped). q_cmd in: the controller's targets, out: the safe ones.
  SafetyResult Apply(const Eigen::VectorXd& q_prev, const Eigen::Vector3d& p_c,
                     const Eigen::Vector3d& h_c, Eigen::VectorXd* q_cmd) const;
  // |f| predicted at the capsule with the arm at q (NaN if undefined there).
  double PredictedForce(const Eigen::VectorXd& q, const Eigen::Vector3d& p_c,
                        const Eigen::Vector3d& h_c) const;
  const SafetyLimits& limits() const { return limits_; }

 private:
  controller::KinematicChain chain_;
  magnetics::MagnetPair magnets_;
  magnetics::WrenchModel model_;
  SafetyLimits limits_;
};

}  // namespace capsim::hardware
