// Conversions between controller types and protocol payloads (see message_convert.h).
#include "hardware/message_convert.h"

#include <cstring>
#include <limits>

namespace capsim::hardware {
namespace {

Vec3 ToVec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d FromVec(const Vec3& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

}  // namespace

void CapsuleMessageToPacket(const controller::CapsuleMessage& m, Packet* packet) {
  packet->header.time = m.time();
  if (m.kind == controller::CapsuleMessage::Kind::kPose) {
    packet->header.type = MessageType::kCapsulePose;
    packet->pose.p = ToVec(m.pose.p_c);
    packet->pose.h = ToVec(m.pose.h_c);
    return;
  }
  packet->header.type = MessageType::kSensorFrame;
  SensorFrameMsg& s = packet->sensors;
  s.saturated = 0;
  for (int k = 0; k < controller::kHallTriplets && k < 2; ++k) {
    s.B_H[k] = ToVec(m.sensors.B_Hk[k]);
    if (m.sensors.hall_saturated[k]) s.saturated |= 1u << k;
  }
  s.accel_I = ToVec(m.sensors.accel_I);
  s.gyro_I = ToVec(m.sensors.gyro_I);
}

bool PacketToCapsuleMessage(const Packet& packet, controller::CapsuleMessage* m) {
  if (packet.header.type == MessageType::kCapsulePose) {
    m->kind = controller::CapsuleMessage::Kind::kPose;
    m->pose.time = packet.header.time;
    m->pose.p_c = FromVec(packet.pose.p);
    m->pose.h_c = FromVec(packet.pose.h);
    return true;
  }
  if (packet.header.type != MessageType::kSensorFrame) return false;
  m->kind = controller::CapsuleMessage::Kind::kSensors;
  m->sensors.time = packet.header.time;
  for (int k = 0; k < controller::kHallTriplets && k < 2; ++k) {
    m->sensors.B_Hk[k] = FromVec(packet.sensors.B_H[k]);
    m->sensors.hall_saturated[k] = (packet.sensors.saturated >> k) & 1u;
  }
  m->sensors.accel_I = FromVec(packet.sensors.accel_I);
  m->sensors.gyro_I = FromVec(packet.sensors.gyro_I);
  return true;
}

bool SetJoints(const Eigen::VectorXd& q, std::uint32_t* count, std::array<double, kMaxJoints>* out) {
  if (q.size() > kMaxJoints) return false;
  out->fill(0.0);
  *count = static_cast<std::uint32_t>(q.size());
  for (Eigen::Index i = 0; i < q.size(); ++i) (*out)[i] = q[i];
  return true;
}

Eigen::VectorXd GetJoints(std::uint32_t count, const std::array<double, kMaxJoints>& q) {
  const int n = static_cast<int>(count <= kMaxJoints ? count : kMaxJoints);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = q[i];
  return v;
}

void SetMessage(const char* text, JointTargets* t) {
  t->message.fill('\0');
  if (text) std::strncpy(t->message.data(), text, kMessageTextSize - 1);
}

void ControlOutputToTargets(const controller::ControlOutput& out, JointTargets* t) {
  SetJoints(out.q_cmd, &t->joint_count, &t->q_cmd);
  t->status = static_cast<std::int32_t>(out.status);
  t->flags = 0;
  if (out.joint_limited) t->flags |= JointTargets::kJointLimited;
  if (out.speed_limited) t->flags |= JointTargets::kSpeedLimited;
  if (out.singular) t->flags |= JointTargets::kSingular;
  if (out.force_limited) t->flags |= JointTargets::kForceLimited;
  t->p_filtered = ToVec(out.pose.p);
  t->h_filtered = ToVec(out.pose.h);
  t->force = ToVec(out.wrench.force);
  t->torque = ToVec(out.wrench.torque);
  SetMessage(out.message, t);
}

void TargetsToControlOutput(const JointTargets& t, controller::ControlOutput* out,
                            std::string* message_storage) {
  out->q_cmd = GetJoints(t.joint_count, t.q_cmd);
  const int last = static_cast<int>(controller::ControlStatus::kInvalidConfig);
  // a code this build does not know (a newer controller) counts as invalid input: hold
  out->status = t.status >= 0 && t.status <= last ? static_cast<controller::ControlStatus>(t.status)
                                                  : controller::ControlStatus::kInvalidInput;
  out->joint_limited = t.flags & JointTargets::kJointLimited;
  out->speed_limited = t.flags & JointTargets::kSpeedLimited;
  out->singular = t.flags & JointTargets::kSingular;
  out->force_limited = t.flags & JointTargets::kForceLimited;
  out->pose.p = FromVec(t.p_filtered);
  out->pose.h = FromVec(t.h_filtered);
  out->wrench.force = FromVec(t.force);
  out->wrench.torque = FromVec(t.torque);
  message_storage->assign(t.message.data(), strnlen(t.message.data(), t.message.size()));
  out->message = message_storage->c_str();
}

void SetEstimate(const controller::CapsuleEstimate* e, JointTargets* t) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  t->estimate_status = e ? static_cast<std::int32_t>(e->status) : JointTargets::kNoEstimate;
  const bool ok = e && e->status == controller::EstimatorStatus::kOk;
  t->estimate_p = ok ? ToVec(e->pose.p_c) : Vec3{nan, nan, nan};
  t->estimate_h = ok ? ToVec(e->pose.h_c) : Vec3{nan, nan, nan};
}

bool TargetsToEstimate(const JointTargets& t, double time, controller::CapsuleEstimate* e) {
  if (t.estimate_status == JointTargets::kNoEstimate) return false;
  const int last = static_cast<int>(controller::EstimatorStatus::kInvalidConfig);
  *e = controller::CapsuleEstimate{};
  e->status = t.estimate_status >= 0 && t.estimate_status <= last
                  ? static_cast<controller::EstimatorStatus>(t.estimate_status)
                  : controller::EstimatorStatus::kInvalidSample;
  e->message = controller::EstimatorStatusName(e->status);
  e->pose.time = time;
  e->pose.p_c = FromVec(t.estimate_p);
  e->pose.h_c = FromVec(t.estimate_h);
  return true;
}

}  // namespace capsim::hardware
