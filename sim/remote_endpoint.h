#pragma once
// The controller side of the simulator's closed loop over the network (`capsim serve`): the
// simulator plays the arm and the capsule electronics. Each control tick it sends the capsule
// message (sensor port) and the measured joints (robot port) to capsim-control, which answers
// with joint targets (hardware/protocol.h); the ControlOutput fields the closed loop uses (q_cmd,
// status, message, filtered pose, predicted wrench, limit flags) come from that packet, and so
// does estimate() (sensors mode: the estimator's status and pose of the step behind the targets;
// nullptr for a controller without an estimator and on ticks the watchdog holds), so the log's
// est_* columns are the controller's, as in process.
//
//   lock-step: the tick waits for the targets that answer this tick's joint state, so the run
//              is deterministic and, with the same code path and doubles sent as raw bytes,
//              bit-identical to the in-process run; while it waits it sends the tick's sample
//              and state again every resend_interval, so that a lost state, answer or sample
//              costs a re-send, not the session (the controller answers a copy of a tick it
//              stepped with that step's targets). Rule: resend_interval at most a quarter of
//              timeout (checked here) and of capsim-control's --robot-timeout (docs/hardware.md);
//              the defaults 0.05 s and 1 s give 20 chances;
//   real-time: ticks are paced to the wall clock (never faster than real time) and use the
//              newest targets received so far (typically the previous tick's: one period of
//              latency, as on the real arm).
// Watchdog (the arm side's): lock-step, no answer within `timeout` for this tick holds the arm
// where it is, with status invalid-input (so the closed loop stops after control.failure_time),
// until targets arrive again (the physics waited: nothing is stale). Real-time, targets older than
// `stall_timeout` mean the controller stalled while the capsule moved on: the arm holds where it
// is for the rest of the session (the closed loop then stops after failure_time), never resuming
// on what a controller with stale state sends later; shorter stalls are ridden through on the
// last targets. Events (watchdog, resumed,
// link drops and sequence gaps) go to the EventLog.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hardware/event_log.h"
#include "hardware/fault_injecting_channel.h"
#include "hardware/packet_port.h"
#include "sim/closed_loop.h"

namespace capsim::sim {

struct RemoteEndpointOptions {
  std::string host = "127.0.0.1";  // address the two ports are bound to
  int robot_port = 0;              // 0: an ephemeral port (robot_port() tells which)
  int sensor_port = 0;
  bool lock_step = true;
  double timeout = 1.0;            // s (wall): the watchdog
  double resend_interval = 0.05;   // s (wall), lock-step: the tick's sample and state again
  double stall_timeout = 0.25;     // s (wall), real-time: targets older than this: hold to the end
  double connect_timeout = 30;     // s (wall): waiting for capsim-control's hellos
  // Faults injected into what this side sends (tests of the link's recovery; none by default).
  hardware::FaultSpec robot_faults, sensor_faults;
};

struct RemoteStats {
  std::uint64_t ticks = 0;
  std::uint64_t answered = 0;        // ticks with targets from the controller
  std::uint64_t watchdog_ticks = 0;  // ticks holding on the watchdog
  std::uint64_t stale_answers = 0;   // targets answering an older tick (lock-step: dropped)
  std::uint64_t resends = 0;         // lock-step: a tick's sample and state sent again
  std::vector<double> round_trip_s;  // lock-step: state sent -> its targets received, wall
};

class RemoteEndpoint : public ControllerEndpoint {
 public:
  // Binds both ports; throws std::runtime_error naming the port if it cannot, or naming --resend
  // if it breaks the rule above. dof: joints.
  RemoteEndpoint(const RemoteEndpointOptions& options, int dof, hardware::EventLog* events);
  ~RemoteEndpoint() override;  // tells the controller the session ended (bye on both ports)

  // Throws std::runtime_error if capsim-control never says hello within connect_timeout.
  const controller::ControlOutput& Tick(const controller::CapsuleMessage& message,
                                        const Eigen::VectorXd& q_meas) override;
  const controller::CapsuleEstimate* estimate() const override {
    return has_estimate_ ? &estimate_ : nullptr;
  }

  int robot_port() const { return robot_port_; }
  int sensor_port() const { return sensor_port_; }
  const RemoteStats& stats() const { return stats_; }
  const hardware::LinkStats& robot_link() const { return robot_->stats(); }
  const hardware::LinkStats& sensor_link() const { return sensor_->stats(); }

 private:
  void Connect();
  bool TakeTargets(const hardware::Packet& p);
  void Hold(const Eigen::VectorXd& q_meas, double t, const char* why);

  RemoteEndpointOptions options_;
  int dof_;
  hardware::EventLog* events_;
  std::unique_ptr<hardware::PacketPort> robot_, sensor_;
  int robot_port_ = 0, sensor_port_ = 0;
  bool connected_ = false;
  bool holding_ = false, has_targets_ = false;
  bool stalled_ = false;  // real-time: held for the rest of the session
  Eigen::VectorXd q_hold_;
  std::uint32_t state_seq_ = 0;   // sequence number of the last joint state sent
  std::uint32_t newest_reply_ = 0;
  double newest_arrival_ = 0;     // wall time the newest targets arrived
  double wall0_ = 0, t0_ = 0;     // real-time pacing origin
  bool paced_ = false;
  controller::ControlOutput out_;
  controller::CapsuleEstimate estimate_;  // of the newest targets taken
  bool has_estimate_ = false;             // ... and they carried one (not holding)
  std::string message_;
  RemoteStats stats_;
};

}  // namespace capsim::sim
