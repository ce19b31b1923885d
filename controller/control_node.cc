// The controller side of one control tick (see control_node.h).
#include "controller/control_node.h"

#include <limits>
#include <utility>

#include "controller/epm_kinematics_rt.h"

namespace capsim::controller {

ControlNode::ControlNode(const ControlParams& params, const KinematicChain& chain,
                         const magnetics::MagnetPair& magnets,
                         std::unique_ptr<Trajectory> trajectory)
    : chain_(chain),
      trajectory_(std::move(trajectory)),
      loop_(params, chain, magnets),
      error_(loop_.error()) {
  if (error_.empty() && !trajectory_) error_ = "trajectory: expected a trajectory";
}

ControlNode::ControlNode(const ControlParams& params, const KinematicChain& chain,
                         const magnetics::MagnetPair& magnets,
                         std::unique_ptr<Trajectory> trajectory,
                         const CapsuleEstimatorParams& estimator)
    : ControlNode(params, chain, magnets, std::move(trajectory)) {
  CapsuleEstimatorParams p = estimator;
  p.epm = magnets.epm;
  estimator_ = std::make_unique<CapsuleEstimator>(p);
  if (error_.empty() && !estimator_->ok()) error_ = estimator_->error();
  J_R_.resize(6, chain_.dof());
}

const ControlOutput& ControlNode::StepWithPose(const PoseMeasurement& pose,
                                               const Eigen::VectorXd& q_meas) {
  if (trajectory_) {
    desired_ = trajectory_->Sample(pose.time);
  } else {
    desired_.h_des.setZero();  // the loop holds with kInvalidInput naming the desired pose
  }
  return loop_.Step(pose, q_meas, desired_);
}

const ControlOutput& ControlNode::HoldWith(double time, const Eigen::VectorXd& q_meas,
                                           const char* message) {
  // a non-finite pose makes the loop hold q_cmd (kInvalidInput) without touching its filter
  PoseMeasurement none;
  none.time = time;
  none.p_c.setConstant(std::numeric_limits<double>::quiet_NaN());
  held_ = StepWithPose(none, q_meas);  // same sizes every tick: no allocation after the first
  held_.message = message;
  return held_;
}

const ControlOutput& ControlNode::Step(const CapsuleMessage& message,
                                       const Eigen::VectorXd& q_meas) {
  if (message.kind == CapsuleMessage::Kind::kPose) return StepWithPose(message.pose, q_meas);
  const double t = message.sensors.time;
  if (!estimator_) return HoldWith(t, q_meas, "sensors: this node has no estimator");
  if (!estimator_->ok()) return HoldWith(t, q_meas, "sensors: invalid estimator parameters");
  if (q_meas.size() != chain_.dof() || !q_meas.allFinite())
    return HoldWith(t, q_meas, "q_meas: expected n finite joint angles");
  Eigen::Isometry3d X_WE;
  CalcEpmPoseAndJacobianInPlace(chain_, q_meas, &X_WE, J_R_);
  const CapsuleEstimate& est = estimator_->Step(message.sensors, X_WE);
  if (est.status != EstimatorStatus::kOk) return HoldWith(t, q_meas, est.message);
  return StepWithPose(est.pose, q_meas);
}

}  // namespace capsim::controller
