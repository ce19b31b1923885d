// The controller side of one control tick (see control_node.h).
#include "controller/control_node.h"

#include <limits>
#include <utility>

namespace capsim::controller {

ControlNode::ControlNode(const ControlParams& params, const KinematicChain& chain,
                         const magnetics::MagnetPair& magnets,
                         std::unique_ptr<Trajectory> trajectory)
    : trajectory_(std::move(trajectory)), loop_(params, chain, magnets), error_(loop_.error()) {
  if (error_.empty() && !trajectory_) error_ = "trajectory: expected a trajectory";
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

const ControlOutput& ControlNode::Step(const CapsuleMessage& message,
                                       const Eigen::VectorXd& q_meas) {
  if (message.kind == CapsuleMessage::Kind::kPose) return StepWithPose(message.pose, q_meas);
  // sensors mode: not wired yet (localization issue); a non-finite pose makes the loop hold
  PoseMeasurement none;
  none.time = message.sensors.time;
  none.p_c.setConstant(std::numeric_limits<double>::quiet_NaN());
  return StepWithPose(none, q_meas);
}

}  // namespace capsim::controller
