#pragma once
// The controller side of a hardware session (capsim-control's loop): joint states from the arm
// and capsule samples from the capsule side in, through controller::ControlNode (the same code the
// simulator runs in process) and the safety guard, joint targets out, one per joint state.
//
// Timing: the arm drives the loop (as in Mitsubishi's real-time external control, every state
// gets exactly one answer, reply_to = its sequence number). A control step runs when a state's
// time reaches the next control tick (tolerance 1% of the period, so a simulator's ticks, whose
// times differ from k dt by round-off, each step once); other states get the last targets again
// (kNoStep). A step needs a capsule sample newer than the last one used and not older than the
// state (waiting up to sensor_wait for it): the sample's time is the controller's time. Without
// one the targets are repeated (sensor-stale event, flags kNoStep | kSensorStale: a lock-step arm
// side sends that tick's sample and state again); a state whose tick has stepped (an arm side's
// re-send after a lost answer) gets that step's targets again; once no fresh sample came for
// sensor_timeout of state time, the controller stops cleanly: it holds the last targets with
// status invalid-input and the kStopped flag until the session ends (sensor-lost event).
// Each step's targets carry the estimator's output (sensors mode; kNoEstimate without an
// estimator, before the first step and once stopped); repeats carry the last step's.
#include <cstdint>

#include <Eigen/Core>

#include "controller/control_node.h"
#include "hardware/event_log.h"
#include "hardware/links.h"
#include "hardware/safety_guard.h"

namespace capsim::hardware {

struct ControlServerOptions {
  double start_timeout = 30;     // s (wall) to wait for the arm's first joint state
  double robot_timeout = 1.0;    // s (wall) without a joint state after the first: give up
  double sensor_wait = 0.005;    // s (wall) a control step waits for its capsule sample
  double sensor_timeout = 0.05;  // s (state time) without a fresh sample: clean stop
  double hello_interval = 0.2;   // s (wall) between hellos until the peers answer
};

enum class ServerExit {
  kBye,          // the arm side ended the session
  kRobotSilent,  // no joint state within robot_timeout
  kNoStart,      // no joint state within start_timeout
};
const char* ServerExitName(ServerExit exit);

struct ServerStats {
  std::uint64_t states = 0;    // joint states answered
  std::uint64_t steps = 0;     // control steps
  std::uint64_t repeats = 0;   // answers without a step (not due, stale sensor, stopped)
  std::uint64_t samples = 0;   // capsule samples received
  std::uint64_t speed_clamps = 0, force_holds = 0;
  bool stopped = false;        // clean stop on lost sensor data
};

class ControlServer {
 public:
  // All pointers must outlive the server; events may be nullptr.
  ControlServer(controller::ControlNode* node, const SafetyGuard* guard, RobotLink* robot,
                SensorLink* sensor, EventLog* events, const ControlServerOptions& options);
  ServerExit Run();
  const ServerStats& stats() const { return stats_; }

 private:
  void HandleState(const Header& header, const JointState& state);
  void DrainSensor(double timeout_s);
  bool FreshSample(double t) const;
  void Answer(std::uint32_t reply_to, double time, std::uint32_t extra_flags);
  void Log(EventKind kind, double time, const std::string& detail);

  controller::ControlNode* node_;
  const SafetyGuard* guard_;
  RobotLink* robot_;
  SensorLink* sensor_;
  EventLog* events_;
  ControlServerOptions options_;
  ServerStats stats_;

  int dof_;
  double dt_, tol_;
  bool stepped_ = false, sensor_heard_ = false, sensor_bye_ = false;
  double next_due_ = 0;
  double last_used_time_ = 0, last_fresh_state_time_ = 0;
  bool has_reference_time_ = false;
  controller::CapsuleMessage newest_;
  bool has_newest_ = false;
  JointTargets last_;        // the last targets sent
  Eigen::VectorXd q_prev_;   // the last targets sent, as a vector
  double last_sensor_hello_ = 0;
};

}  // namespace capsim::hardware
