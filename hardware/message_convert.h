#pragma once
// Between the controller's types (Eigen, controller::ControlOutput / CapsuleMessage) and the
// protocol's fixed-size payloads. Every double is copied unchanged, so a value that crosses the
// link is bit-identical to the one the sender had.
#include <string>

#include <Eigen/Core>

#include "controller/control_node.h"
#include "hardware/protocol.h"

namespace capsim::hardware {

// A capsule message as a packet (kCapsulePose or kSensorFrame; header.time = message.time()).
void CapsuleMessageToPacket(const controller::CapsuleMessage& message, Packet* packet);
// The reverse; false if the packet is neither type.
bool PacketToCapsuleMessage(const Packet& packet, controller::CapsuleMessage* message);

// q (size <= kMaxJoints) -> state / targets joint fields; false if q is too long.
bool SetJoints(const Eigen::VectorXd& q, std::uint32_t* count, std::array<double, kMaxJoints>* out);
Eigen::VectorXd GetJoints(std::uint32_t count, const std::array<double, kMaxJoints>& q);

// The controller's output as targets (q_cmd, status, flags, diagnostics, message text).
void ControlOutputToTargets(const controller::ControlOutput& out, JointTargets* targets);
// The reverse, for the fields the simulator uses (q_cmd, status, message, pose.p/h, wrench,
// the limit flags); *message_storage keeps the text that out->message points to.
void TargetsToControlOutput(const JointTargets& targets, controller::ControlOutput* out,
                            std::string* message_storage);
void SetMessage(const char* text, JointTargets* targets);

// The estimator's output into the targets' estimate fields (nullptr: kNoEstimate, NaN pose). The
// pose is copied only when the status is ok, as the estimator's pose is valid only then.
void SetEstimate(const controller::CapsuleEstimate* estimate, JointTargets* targets);
// The reverse, for what the simulator logs (status, pose.p_c, pose.h_c; pose.time = time; message
// = the status name; the filter's internals do not cross the link). False for kNoEstimate. A
// code this build does not know (a newer controller) counts as rejected: kInvalidSample.
bool TargetsToEstimate(const JointTargets& targets, double time,
                       controller::CapsuleEstimate* estimate);

}  // namespace capsim::hardware
