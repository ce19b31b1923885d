// The closed loop's controller over the network (see remote_endpoint.h).
#include "sim/remote_endpoint.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "hardware/message_convert.h"
#include "hardware/udp_channel.h"

namespace capsim::sim {

using hardware::EventKind;
using hardware::MessageType;
using hardware::MonotonicSeconds;
using hardware::Packet;

namespace {

std::unique_ptr<hardware::PacketPort> BindPort(const std::string& host, int port, const char* name,
                                               const hardware::FaultSpec& faults, hardware::EventLog* events,
                                               int* bound) {
  std::string error;
  std::unique_ptr<hardware::UdpChannel> channel = hardware::UdpChannel::Bind(host, port, &error);
  if (!channel) throw std::runtime_error(std::string("--") + name + "-port: " + error);
  *bound = channel->local_port();
  const bool faulty = faults.drop > 0 || faults.duplicate > 0 || faults.reorder > 0 || faults.corrupt > 0 ||
                      faults.silent_count > 0;
  if (faulty)
    return std::make_unique<hardware::PacketPort>(
        std::make_unique<hardware::FaultInjectingChannel>(std::move(channel), faults), name, events);
  return std::make_unique<hardware::PacketPort>(std::move(channel), name, events);
}

void SleepUntil(double wall) {
  const double dt = wall - MonotonicSeconds();
  if (dt <= 0) return;
  timespec ts;
  ts.tv_sec = static_cast<time_t>(dt);
  ts.tv_nsec = static_cast<long>((dt - static_cast<double>(ts.tv_sec)) * 1e9);
  nanosleep(&ts, nullptr);
}

}  // namespace

RemoteEndpoint::RemoteEndpoint(const RemoteEndpointOptions& options, int dof,
                               hardware::EventLog* events)
    : options_(options), dof_(dof), events_(events) {
  if (!(options.stall_timeout > 0))
    throw std::runtime_error("--stall " + std::to_string(options.stall_timeout) + ": expected > 0");
  if (options.lock_step && !(options.resend_interval > 0 && options.resend_interval <= 0.25 * options.timeout)) {
    throw std::runtime_error("--resend " + std::to_string(options.resend_interval) +
                             ": expected > 0 and at most a quarter of --timeout (" + std::to_string(options.timeout) +
                             " s), so that a lost packet is sent again in time");
  }
  if (dof < 1 || dof > hardware::kMaxJoints) {
    throw std::runtime_error("arm: the protocol carries 1.." + std::to_string(hardware::kMaxJoints) +
                             " joints, this arm has " + std::to_string(dof));
  }
  robot_ = BindPort(options.host, options.robot_port, "robot", options.robot_faults, events, &robot_port_);
  sensor_ = BindPort(options.host, options.sensor_port, "sensor", options.sensor_faults, events, &sensor_port_);
}

RemoteEndpoint::~RemoteEndpoint() {
  Packet bye;
  bye.header.type = MessageType::kBye;
  robot_->Send(&bye);
  bye.header.type = MessageType::kBye;
  sensor_->Send(&bye);
}

void RemoteEndpoint::Connect() {
  // both ports need a hello: it tells us where capsim-control listens
  const double deadline = MonotonicSeconds() + options_.connect_timeout;
  for (hardware::PacketPort* port : {robot_.get(), sensor_.get()}) {
    Packet p;
    for (;;) {
      if (!port->Receive(&p, deadline - MonotonicSeconds())) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "no capsim-control said hello on the %s port %d within %.3g s",
                      port->name().c_str(), port == robot_.get() ? robot_port_ : sensor_port_,
                      options_.connect_timeout);
        throw std::runtime_error(buf);
      }
      if (p.header.type == MessageType::kHello) break;
    }
  }
  connected_ = true;
}

bool RemoteEndpoint::TakeTargets(const Packet& p) {
  if (p.header.type != MessageType::kJointTargets) return false;
  if (static_cast<int>(p.targets.joint_count) != dof_) {
    if (events_) {
      events_->Log(EventKind::kPacketDropped, p.header.time,
                   "robot: targets for " + std::to_string(p.targets.joint_count) + " joints");
    }
    return false;
  }
  hardware::TargetsToControlOutput(p.targets, &out_, &message_);
  has_estimate_ = hardware::TargetsToEstimate(p.targets, p.header.time, &estimate_);
  has_targets_ = true;
  newest_reply_ = p.targets.reply_to;
  newest_arrival_ = MonotonicSeconds();
  return true;
}

void RemoteEndpoint::Hold(const Eigen::VectorXd& q_meas, double t, const char* why) {
  if (!holding_) {
    q_hold_ = q_meas;
    holding_ = true;
    if (events_) events_->Log(EventKind::kWatchdog, t, why);
  }
  ++stats_.watchdog_ticks;
  has_estimate_ = false;  // the held arm stands on no estimate
  out_ = controller::ControlOutput{};
  out_.q_cmd = q_hold_;
  out_.status = controller::ControlStatus::kInvalidInput;
  out_.message = stalled_ ? "watchdog: capsim-control stalled (real time): holding until the session ends"
                          : "watchdog: no joint targets from capsim-control within --timeout: holding";
  out_.pose.p.setConstant(std::nan(""));
  out_.wrench.force.setConstant(std::nan(""));
}

const controller::ControlOutput& RemoteEndpoint::Tick(const controller::CapsuleMessage& message,
                                                      const Eigen::VectorXd& q_meas) {
  if (!connected_) Connect();
  const double t = message.time();
  ++stats_.ticks;
  if (!options_.lock_step) {
    if (!paced_) {
      wall0_ = MonotonicSeconds();
      t0_ = t;
      paced_ = true;
    }
    SleepUntil(wall0_ + (t - t0_));
  }
  // capsule first: when the joint state arrives, this tick's sample is already there
  Packet sample;
  hardware::CapsuleMessageToPacket(message, &sample);
  sensor_->Send(&sample);
  Packet state;
  state.header.type = MessageType::kJointState;
  state.header.time = t;
  hardware::SetJoints(q_meas, &state.joint_state.joint_count, &state.joint_state.q);
  state.joint_state.flags = holding_ ? hardware::JointState::kHolding : 0;
  robot_->Send(&state);
  state_seq_ = state.header.sequence;
  const double sent = MonotonicSeconds();

  bool answered = false;
  Packet p;
  if (options_.lock_step) {
    // this tick's state and its copies: a lost state, answer or sample is made good by sending the
    // tick's sample and state again every resend_interval (the controller answers a copy of a
    // stepped tick with that step's targets, kNoStep, and steps a copy it had no sample for)
    const double deadline = sent + options_.timeout;
    std::vector<std::uint32_t> copies = {state_seq_};
    double next_resend = sent + options_.resend_interval;
    for (;;) {
      const double now = MonotonicSeconds();
      if (now >= deadline) break;
      if (now >= next_resend) {
        sensor_->Send(&sample);
        robot_->Send(&state);
        copies.push_back(state.header.sequence);
        ++stats_.resends;
        next_resend = now + options_.resend_interval;
        continue;
      }
      if (!robot_->Receive(&p, std::min(deadline, next_resend) - now)) continue;
      if (p.header.type != MessageType::kJointTargets) continue;
      if (std::find(copies.begin(), copies.end(), p.targets.reply_to) == copies.end()) {
        ++stats_.stale_answers;  // a late answer to an earlier tick
        continue;
      }
      if (p.targets.flags & hardware::JointTargets::kSensorStale) {
        next_resend = MonotonicSeconds();  // the sample was lost: both again, now
        continue;
      }
      if (TakeTargets(p)) {
        answered = true;
        stats_.round_trip_s.push_back(MonotonicSeconds() - sent);
        break;
      }
    }
  } else {
    // the newest targets received so far, without waiting
    while (robot_->Receive(&p, 0)) {
      if (p.header.type != MessageType::kJointTargets) continue;
      if (has_targets_ && static_cast<std::int32_t>(p.targets.reply_to - newest_reply_) < 0) {
        ++stats_.stale_answers;
        continue;
      }
      TakeTargets(p);
    }
    // a controller that stalled (its newest targets older than stall_timeout) has stale state:
    // the arm holds for the rest of the session rather than resume on what it sends later
    answered = !stalled_ && has_targets_ && MonotonicSeconds() - newest_arrival_ <= options_.stall_timeout;
    if (has_targets_ && !answered && !stalled_) {
      stalled_ = true;
      char why[160];
      std::snprintf(why, sizeof why,
                    "watchdog: no joint targets within --stall %.3g s (real time): holding until the session ends",
                    options_.stall_timeout);
      Hold(q_meas, t, why);
      return out_;
    }
    if (!has_targets_ && !holding_) {
      // start-up: the first answer cannot be there yet; hold without calling it a fault
      has_estimate_ = false;
      out_ = controller::ControlOutput{};
      out_.q_cmd = q_meas;
      out_.status = controller::ControlStatus::kInvalidInput;
      out_.message = "waiting for the first joint targets";
      out_.pose.p.setConstant(std::nan(""));
      out_.wrench.force.setConstant(std::nan(""));
      if (sent - wall0_ > options_.timeout) Hold(q_meas, t, "watchdog: no joint targets yet");
      return out_;
    }
  }
  if (answered) {
    ++stats_.answered;
    if (holding_ && events_) events_->Log(EventKind::kResumed, t, "robot: joint targets again");
    holding_ = false;
    return out_;
  }
  char why[128];
  std::snprintf(why, sizeof why, "watchdog: no joint targets within %.3g s: holding position",
                options_.timeout);
  Hold(q_meas, t, why);
  return out_;
}

}  // namespace capsim::sim
