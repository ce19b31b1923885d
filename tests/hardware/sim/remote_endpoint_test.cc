// RemoteEndpoint (capsim serve's controller side) against the ControlServer (capsim-control's
// loop) over loopback UDP, driven tick by tick without physics: lock-step answers equal the
// in-process node bit for bit; a silent controller trips the arm-side watchdog (hold position,
// event), answers again resume it; real-time mode uses the newest targets.
#include "sim/remote_endpoint.h"

#include <cmath>
#include <cstring>
#include <thread>

#include <gtest/gtest.h>

#include "hardware/control_server.h"
#include "hardware/fault_injecting_channel.h"
#include "hardware/links.h"
#include "hardware/message_convert.h"
#include "hardware/udp_channel.h"
#include "scene/scene_chain.h"
#include "scene/scene_control_node.h"
#include "scene/scene_loader.h"

namespace capsim::sim {
namespace {

using hardware::EventKind;

struct Rig {
  Scene scene = LoadScene(std::string(CAPSIM_SOURCE_DIR) + "/scenes/sine.yaml");
  controller::KinematicChain chain = LoadSceneChain(scene);

  static controller::CapsuleMessage Sample(int k) {
    controller::CapsuleMessage m;
    m.pose.time = 0.01 * k;
    m.pose.p_c = Eigen::Vector3d(0.2 + 2e-4 * k, 0.003 * std::sin(0.9 * k), 0.02);
    m.pose.h_c = Eigen::Vector3d(1, 0.04 * std::cos(0.5 * k), 0).normalized();
    return m;
  }
};

// capsim-control's loop in a thread, connected to the endpoint's ports.
struct Controller {
  std::unique_ptr<controller::ControlNode> node;
  std::unique_ptr<hardware::SafetyGuard> guard;
  hardware::EventLog events;
  std::unique_ptr<hardware::UdpRobotLink> robot;
  std::unique_ptr<hardware::UdpSensorLink> sensor;
  std::unique_ptr<hardware::ControlServer> server;
  std::thread thread;
  hardware::ServerExit exit = hardware::ServerExit::kNoStart;

  Controller(const Rig& s, int robot_port, int sensor_port, const hardware::FaultSpec& robot_faults = {}) {
    node = MakeSceneControlNode(s.scene, s.chain);
    hardware::SafetyLimits limits;
    limits.dt = node->dt();
    limits.max_joint_speed.resize(s.chain.dof());
    for (int i = 0; i < s.chain.dof(); ++i) limits.max_joint_speed[i] = s.chain.joints[i].max_velocity;
    magnetics::MagnetPair magnets;
    magnets.epm = s.scene.epm;
    magnets.capsule = s.scene.capsule.magnet;
    guard = std::make_unique<hardware::SafetyGuard>(s.chain, magnets, s.scene.control.params.model, limits);
    std::string error;
    robot = std::make_unique<hardware::UdpRobotLink>(
        std::make_unique<hardware::FaultInjectingChannel>(hardware::UdpChannel::Connect("127.0.0.1", robot_port, &error),
                                                          robot_faults),
        &events);
    sensor = hardware::UdpSensorLink::Connect("127.0.0.1", sensor_port, &events, &error);
    hardware::ControlServerOptions o;
    o.robot_timeout = 2.0;
    server = std::make_unique<hardware::ControlServer>(node.get(), guard.get(), robot.get(),
                                                       sensor.get(), &events, o);
    thread = std::thread([this] { exit = server->Run(); });
  }
  ~Controller() {
    if (thread.joinable()) thread.join();
  }
};

TEST(RemoteEndpoint, LockStepAnswersEqualTheInProcessNodeBitForBit) {
  Rig s;
  hardware::EventLog events;
  RemoteEndpointOptions o;
  o.timeout = 2.0;
  auto endpoint = std::make_unique<RemoteEndpoint>(o, s.chain.dof(), &events);
  Controller c(s, endpoint->robot_port(), endpoint->sensor_port());
  auto reference = MakeSceneControlNode(s.scene, s.chain);
  Eigen::VectorXd q = s.scene.arm.q0;
  for (int k = 0; k < 50; ++k) {
    const controller::CapsuleMessage m = Rig::Sample(k);
    const controller::ControlOutput& remote = endpoint->Tick(m, q);
    const controller::ControlOutput& local = reference->Step(m, q);
    ASSERT_EQ(remote.q_cmd.size(), local.q_cmd.size());
    EXPECT_EQ(0, std::memcmp(remote.q_cmd.data(), local.q_cmd.data(), 8 * local.q_cmd.size())) << k;
    EXPECT_EQ(remote.status, local.status) << k;
    EXPECT_EQ(0, std::memcmp(remote.pose.p.data(), local.pose.p.data(), 24)) << k;
    EXPECT_EQ(0, std::memcmp(remote.wrench.force.data(), local.wrench.force.data(), 24)) << k;
    EXPECT_STREQ(remote.message, local.message);
    EXPECT_EQ(endpoint->estimate(), nullptr);  // as local: no estimator in truth-noise mode
    q = local.q_cmd;
  }
  EXPECT_EQ(endpoint->stats().answered, 50u);
  EXPECT_EQ(endpoint->stats().watchdog_ticks, 0u);
  endpoint.reset();  // bye
  c.thread.join();
  EXPECT_EQ(c.exit, hardware::ServerExit::kBye);
  EXPECT_EQ(events.count(EventKind::kWatchdog), 0u);
}

// Lock-step with a tenth of every datagram lost, both ways (joint states, capsule samples, joint
// targets, hellos; seeded, so the same ones each run): each loss costs a re-send, not the session,
// and the answers still equal the in-process node's bit for bit (a re-sent state of a tick the
// controller stepped gets that step's targets again, never a second step).
TEST(RemoteEndpoint, LockStepRecoversFromLostPacketsBitIdentical) {
  Rig s;
  hardware::EventLog events;
  RemoteEndpointOptions o;
  o.timeout = 2.0;
  o.resend_interval = 0.01;
  o.robot_faults.drop = 0.1, o.robot_faults.seed = 3;
  o.sensor_faults.drop = 0.1, o.sensor_faults.seed = 4;
  auto endpoint = std::make_unique<RemoteEndpoint>(o, s.chain.dof(), &events);
  hardware::FaultSpec controller_faults;
  controller_faults.drop = 0.1, controller_faults.seed = 5;
  Controller c(s, endpoint->robot_port(), endpoint->sensor_port(), controller_faults);
  auto reference = MakeSceneControlNode(s.scene, s.chain);
  Eigen::VectorXd q = s.scene.arm.q0;
  const int ticks = 200;
  for (int k = 0; k < ticks; ++k) {
    const controller::CapsuleMessage m = Rig::Sample(k);
    const controller::ControlOutput& remote = endpoint->Tick(m, q);
    const controller::ControlOutput& local = reference->Step(m, q);
    ASSERT_EQ(remote.q_cmd.size(), local.q_cmd.size()) << k;
    ASSERT_EQ(0, std::memcmp(remote.q_cmd.data(), local.q_cmd.data(), 8 * local.q_cmd.size())) << k;
    ASSERT_EQ(remote.status, local.status) << k;
    ASSERT_EQ(0, std::memcmp(remote.pose.p.data(), local.pose.p.data(), 24)) << k;
    q = local.q_cmd;
  }
  EXPECT_EQ(endpoint->stats().answered, static_cast<std::uint64_t>(ticks));
  EXPECT_EQ(endpoint->stats().watchdog_ticks, 0u);
  // about 10 % of states, 10 % of samples and 10 % of answers were lost: some 50 re-sends
  EXPECT_GT(endpoint->stats().resends, 20u);
  EXPECT_EQ(c.server->stats().steps, static_cast<std::uint64_t>(ticks));  // one step per tick
  endpoint.reset();  // bye (it may be lost too: the controller then stops on its robot timeout)
  c.thread.join();
  EXPECT_TRUE(c.exit == hardware::ServerExit::kBye || c.exit == hardware::ServerExit::kRobotSilent);
}

// A controller that says hello and then answers only when told to.
struct ManualController {
  std::unique_ptr<hardware::PacketPort> robot, sensor;
  ManualController(int robot_port, int sensor_port) {
    std::string error;
    robot = std::make_unique<hardware::PacketPort>(
        hardware::UdpChannel::Connect("127.0.0.1", robot_port, &error), "robot", nullptr);
    sensor = std::make_unique<hardware::PacketPort>(
        hardware::UdpChannel::Connect("127.0.0.1", sensor_port, &error), "sensor", nullptr);
    hardware::Packet hello;
    hello.header.type = hardware::MessageType::kHello;
    robot->Send(&hello);
    hello.header.type = hardware::MessageType::kHello;
    sensor->Send(&hello);
  }
  // answers the joint state of time t_state (skipping older ones) with q_cmd
  void AnswerIn(double delay_s, double t_state, const Eigen::VectorXd& q_cmd, std::thread* t) {
    *t = std::thread([this, delay_s, t_state, q_cmd] {
      hardware::Packet p;
      do {
        if (!robot->Receive(&p, 5.0)) return;
      } while (p.header.type != hardware::MessageType::kJointState || p.header.time != t_state);
      std::this_thread::sleep_for(std::chrono::duration<double>(delay_s));
      hardware::Packet a;
      a.header.type = hardware::MessageType::kJointTargets;
      hardware::SetJoints(q_cmd, &a.targets.joint_count, &a.targets.q_cmd);
      a.targets.reply_to = p.header.sequence;
      robot->Send(&a);
    });
  }
};

TEST(RemoteEndpoint, SilentControllerTripsTheWatchdogAndAnswersResume) {
  Rig s;
  hardware::EventLog events;
  RemoteEndpointOptions o;
  o.timeout = 0.1;
  o.resend_interval = 0.02;
  RemoteEndpoint endpoint(o, s.chain.dof(), &events);
  ManualController c(endpoint.robot_port(), endpoint.sensor_port());
  const Eigen::VectorXd q0 = s.scene.arm.q0;
  Eigen::VectorXd q_cmd = q0;
  q_cmd[0] += 0.001;
  std::thread t;
  c.AnswerIn(0, 0.0, q_cmd, &t);
  const controller::ControlOutput& out = endpoint.Tick(Rig::Sample(0), q0);
  t.join();
  EXPECT_EQ(out.q_cmd, q_cmd);
  // silence: held where the arm is, invalid-input (the closed loop stops after failure_time)
  Eigen::VectorXd q1 = q0;
  q1[1] += 0.0005;  // the arm moved a little since
  const double t0 = hardware::MonotonicSeconds();
  for (int k = 1; k <= 3; ++k) {
    const controller::ControlOutput& held = endpoint.Tick(Rig::Sample(k), k == 1 ? q1 : q0);
    EXPECT_EQ(held.q_cmd, q1);  // the position when the watchdog fired, not later readings
    EXPECT_EQ(held.status, controller::ControlStatus::kInvalidInput);
  }
  EXPECT_GE(hardware::MonotonicSeconds() - t0, 0.3 * 0.9);  // each tick waited its timeout
  EXPECT_EQ(events.count(EventKind::kWatchdog), 1u);       // one event per hold, not per tick
  EXPECT_EQ(endpoint.stats().watchdog_ticks, 3u);
  // an answer for this tick resumes (the unanswered states of ticks 1-3 are skipped)
  c.AnswerIn(0.0, Rig::Sample(4).time(), q_cmd, &t);
  const controller::ControlOutput& resumed = endpoint.Tick(Rig::Sample(4), q1);
  t.join();
  EXPECT_EQ(resumed.q_cmd, q_cmd);
  EXPECT_EQ(events.count(EventKind::kResumed), 1u);
}

TEST(RemoteEndpoint, RealTimeModeUsesTheNewestTargetsAndPacesToTheClock) {
  Rig s;
  hardware::EventLog events;
  RemoteEndpointOptions o;
  o.lock_step = false;
  o.timeout = 0.5;
  auto endpoint = std::make_unique<RemoteEndpoint>(o, s.chain.dof(), &events);
  Controller c(s, endpoint->robot_port(), endpoint->sensor_port());
  Eigen::VectorXd q = s.scene.arm.q0;
  const double t0 = hardware::MonotonicSeconds();
  int from_controller = 0;
  for (int k = 0; k < 30; ++k) {
    const controller::ControlOutput& out = endpoint->Tick(Rig::Sample(k), q);
    if (out.status != controller::ControlStatus::kInvalidInput) ++from_controller;
    q = out.q_cmd;
  }
  const double wall = hardware::MonotonicSeconds() - t0;
  EXPECT_GE(wall, 0.29 * 0.95);  // 30 ticks of 10 ms: never faster than real time
  EXPECT_GE(from_controller, 25);  // after the first tick or two, answers keep up
  EXPECT_EQ(endpoint->stats().watchdog_ticks, 0u);
  endpoint.reset();
  c.thread.join();
}

// Real time: a controller that pauses (as SIGSTOP would) for longer than --stall while the ticks
// go on: the arm holds from the tick the stall is seen, and keeps holding when the controller's
// answers come again (its state is stale: the capsule moved on meanwhile) until the session ends;
// the closed loop then stops on the held status after control.failure_time.
TEST(RemoteEndpoint, RealTimeStallHoldsForTheRestOfTheSession) {
  Rig s;
  hardware::EventLog events;
  RemoteEndpointOptions o;
  o.lock_step = false;
  o.stall_timeout = 0.05;
  RemoteEndpoint endpoint(o, s.chain.dof(), &events);
  ManualController c(endpoint.robot_port(), endpoint.sensor_port());
  const Eigen::VectorXd q0 = s.scene.arm.q0;
  Eigen::VectorXd q_cmd = q0;
  q_cmd[0] += 0.001;
  // answers on time for the first ticks
  std::thread answer;
  int k = 0;
  for (; k < 5; ++k) {
    c.AnswerIn(0, Rig::Sample(k).time(), q_cmd, &answer);
    endpoint.Tick(Rig::Sample(k), q0);
    answer.join();
  }
  // the controller pauses for 12 ticks (120 ms > the 50 ms stall limit)
  int held = 0;
  for (; k < 17; ++k) held += endpoint.Tick(Rig::Sample(k), q0).status == controller::ControlStatus::kInvalidInput;
  EXPECT_GE(held, 6);  // from the tick the newest targets were 50 ms old
  // it answers again: the arm stays held
  for (; k < 27; ++k) {
    c.AnswerIn(0, Rig::Sample(k).time(), q_cmd, &answer);
    const controller::ControlOutput& out = endpoint.Tick(Rig::Sample(k), q0);
    answer.join();
    EXPECT_EQ(out.status, controller::ControlStatus::kInvalidInput) << k;
    EXPECT_EQ(out.q_cmd, q0) << k;
  }
  EXPECT_EQ(events.count(EventKind::kWatchdog), 1u);
  EXPECT_EQ(events.count(EventKind::kResumed), 0u);
}

}  // namespace
}  // namespace capsim::sim
