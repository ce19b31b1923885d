// The controller side of a hardware session (see control_server.h).
#include "hardware/control_server.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "hardware/message_convert.h"

namespace capsim::hardware {

const char* ServerExitName(ServerExit exit) {
  switch (exit) {
    case ServerExit::kBye: return "bye";
    case ServerExit::kRobotSilent: return "robot-silent";
    case ServerExit::kNoStart: return "no-start";
  }
  return "unknown";
}

ControlServer::ControlServer(controller::ControlNode* node, const SafetyGuard* guard,
                             RobotLink* robot, SensorLink* sensor, EventLog* events,
                             const ControlServerOptions& options)
    : node_(node), guard_(guard), robot_(robot), sensor_(sensor), events_(events),
      options_(options), dof_(node->dof()), dt_(node->dt()), tol_(0.01 * node->dt()) {}

void ControlServer::Log(EventKind kind, double time, const std::string& detail) {
  if (events_) events_->Log(kind, time, detail);
}

ServerExit ControlServer::Run() {
  const double t_start = MonotonicSeconds();
  robot_->SendHello(dof_);
  sensor_->SendHello();
  last_sensor_hello_ = t_start;
  bool started = false;
  for (;;) {
    Header header;
    JointState state;
    const double wait = started ? options_.robot_timeout : options_.hello_interval;
    const Received got = robot_->ReceiveState(wait, &header, &state);
    const double now = MonotonicSeconds();
    if (got == Received::kBye) {
      Log(EventKind::kStop, header.time, "the arm side ended the session");
      return ServerExit::kBye;
    }
    if (got == Received::kNothing) {
      if (started) {
        char buf[96];
        std::snprintf(buf, sizeof buf, "robot: no joint state within %.3g s", options_.robot_timeout);
        Log(EventKind::kPeerSilent, std::nan(""), buf);
        return ServerExit::kRobotSilent;
      }
      if (now - t_start >= options_.start_timeout) {
        Log(EventKind::kPeerSilent, std::nan(""), "robot: no joint state since the start");
        return ServerExit::kNoStart;
      }
      robot_->SendHello(dof_);  // the arm may have started after us
      sensor_->SendHello();
      last_sensor_hello_ = now;
      continue;
    }
    if (!started) Log(EventKind::kConnected, header.time, "robot: first joint state");
    started = true;
    if (!sensor_heard_ && now - last_sensor_hello_ >= options_.hello_interval) {
      sensor_->SendHello();
      last_sensor_hello_ = now;
    }
    HandleState(header, state);
  }
}

void ControlServer::DrainSensor(double timeout_s) {
  const double deadline = MonotonicSeconds() + timeout_s;
  controller::CapsuleMessage m;
  for (;;) {
    const Received got = sensor_->ReceiveSample(deadline - MonotonicSeconds(), &m);
    if (got == Received::kNothing) return;
    if (got == Received::kBye) {
      sensor_bye_ = true;
      continue;
    }
    if (!sensor_heard_) Log(EventKind::kConnected, m.time(), "sensor: first capsule sample");
    sensor_heard_ = true;
    ++stats_.samples;
    if (!has_newest_ || m.time() > newest_.time()) {
      newest_ = m;
      has_newest_ = true;
    }
    if (FreshSample(m.time())) return;  // what this tick waited for
  }
}

bool ControlServer::FreshSample(double t) const {
  return has_newest_ && newest_.time() >= t - tol_ && (!stepped_ || newest_.time() > last_used_time_);
}

void ControlServer::Answer(std::uint32_t reply_to, double time, std::uint32_t extra_flags) {
  JointTargets t = last_;
  t.reply_to = reply_to;
  t.flags |= extra_flags;
  robot_->SendTargets(t, time);
}

void ControlServer::HandleState(const Header& header, const JointState& state) {
  ++stats_.states;
  const double t = header.time;
  if (static_cast<int>(state.joint_count) != dof_) {
    Log(EventKind::kPacketDropped, t,
        "robot: joint state with " + std::to_string(state.joint_count) + " joints, expected " +
            std::to_string(dof_));
    return;
  }
  const Eigen::VectorXd q_meas = GetJoints(state.joint_count, state.q);
  if (!has_reference_time_) {
    // before any step the answer is "hold where you are"
    last_fresh_state_time_ = t;
    has_reference_time_ = true;
    SetJoints(q_meas, &last_.joint_count, &last_.q_cmd);
    last_.status = static_cast<std::int32_t>(controller::ControlStatus::kInvalidInput);
    SetMessage("waiting for the first control step", &last_);
    q_prev_ = q_meas;
  }
  DrainSensor(0);
  const bool due = !stepped_ || t >= next_due_ - tol_;
  if (stats_.stopped || !due) {
    ++stats_.repeats;
    Answer(header.sequence, t, JointTargets::kNoStep);
    return;
  }
  if (!FreshSample(t)) DrainSensor(options_.sensor_wait);
  if (!FreshSample(t)) {
    ++stats_.repeats;
    if (t - last_fresh_state_time_ > options_.sensor_timeout + tol_ || sensor_bye_) {
      stats_.stopped = true;
      last_.status = static_cast<std::int32_t>(controller::ControlStatus::kInvalidInput);
      last_.flags = JointTargets::kStopped;
      SetMessage("stopped: capsule sensor data lost", &last_);
      SetEstimate(nullptr, &last_);  // no estimate behind a stop
      char buf[128];
      std::snprintf(buf, sizeof buf, "no fresh capsule sample for %.3f s: clean stop, holding",
                    t - last_fresh_state_time_);
      Log(EventKind::kSensorLost, t, buf);
      Answer(header.sequence, t, 0);
    } else {
      Log(EventKind::kSensorStale, t, "no capsule sample for this tick: targets repeated");
      Answer(header.sequence, t, JointTargets::kNoStep | JointTargets::kSensorStale);
    }
    return;
  }
  last_fresh_state_time_ = t;
  const controller::CapsuleMessage sample = newest_;
  const controller::ControlOutput& out = node_->Step(sample, q_meas);
  ++stats_.steps;
  stepped_ = true;
  last_used_time_ = sample.time();
  next_due_ = next_due_ + dt_ > t + tol_ ? next_due_ + dt_ : t + dt_;  // no catch-up bursts
  JointTargets targets;
  ControlOutputToTargets(out, &targets);
  SetEstimate(node_->estimate(), &targets);  // what the step stood on (sensors mode)
  Eigen::VectorXd q_cmd = out.q_cmd.size() == dof_ ? out.q_cmd : q_prev_;
  const SafetyResult safe = guard_->Apply(q_prev_, out.pose.p, out.pose.h, &q_cmd);
  if (safe.speed_clamped) {
    ++stats_.speed_clamps;
    targets.flags |= JointTargets::kSafetySpeed;
    Log(EventKind::kSpeedLimit, t,
        "joint " + std::to_string(safe.clamped_joint + 1) + " step clamped to the speed limit");
  }
  if (safe.force_held) {
    ++stats_.force_holds;
    targets.flags |= JointTargets::kSafetyForce;
    char buf[128];
    std::snprintf(buf, sizeof buf, "predicted |f| above %.3g N: step refused, holding",
                  guard_->limits().max_force);
    Log(EventKind::kForceLimit, t, buf);
  }
  SetJoints(q_cmd, &targets.joint_count, &targets.q_cmd);
  targets.reply_to = header.sequence;
  q_prev_ = q_cmd;
  last_ = targets;
  last_.flags &= ~(JointTargets::kSafetySpeed | JointTargets::kSafetyForce);
  robot_->SendTargets(targets, t);
}

}  // namespace capsim::hardware
