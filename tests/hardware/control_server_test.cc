// ControlServer (capsim-control's loop) against a scripted arm and capsule over in-memory links:
// the targets equal an in-process ControlNode's bit for bit; injected loss, duplicates,
// reordering and garbage do not crash it and are counted and logged; a silent arm ends the
// session, silent sensors make it stop cleanly (holding), and the safety guard's limits act.
#include "hardware/control_server.h"

#include <cmath>
#include <cstring>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "hardware/fault_injecting_channel.h"
#include "hardware/message_convert.h"
#include "magnetics/cylinder_field.h"
#include "memory_channel.h"
#include "scene/scene_chain.h"
#include "scene/scene_control_node.h"
#include "scene/scene_loader.h"

namespace capsim::hardware {
namespace {

struct Session {
  sim::Scene scene = sim::LoadScene(std::string(CAPSIM_SOURCE_DIR) + "/scenes/sine.yaml");
  controller::KinematicChain chain = sim::LoadSceneChain(scene);
  std::unique_ptr<controller::ControlNode> node = sim::MakeSceneControlNode(scene, chain);
  std::unique_ptr<controller::ControlNode> reference = sim::MakeSceneControlNode(scene, chain);
  magnetics::MagnetPair magnets;
  std::unique_ptr<SafetyGuard> guard;
  EventLog events;
  std::unique_ptr<PacketPort> arm, capsule;  // the arm's and the capsule's ends
  std::unique_ptr<UdpRobotLink> robot;
  std::unique_ptr<UdpSensorLink> sensor;
  std::unique_ptr<ControlServer> server;
  std::thread thread;
  ServerExit exit = ServerExit::kNoStart;

  // faults: on the arm -> controller and capsule -> controller directions, and controller -> arm
  explicit Session(const FaultSpec* to_controller = nullptr, const FaultSpec* to_arm = nullptr,
                   double max_joint_speed = 0, ControlServerOptions options = Options()) {
    Start(to_controller, to_arm, max_joint_speed, options);
  }
  // another scene (e.g. localization.mode sensors) for the node and the reference
  explicit Session(sim::Scene other) : scene(std::move(other)) {
    Start(nullptr, nullptr, 0, Options());
  }
  void Start(const FaultSpec* to_controller, const FaultSpec* to_arm, double max_joint_speed,
             ControlServerOptions options) {
    magnets.epm = scene.epm;
    magnets.capsule = scene.capsule.magnet;
    SafetyLimits limits;
    limits.dt = node->dt();
    limits.max_joint_speed.resize(chain.dof());
    for (int i = 0; i < chain.dof(); ++i) {
      limits.max_joint_speed[i] = max_joint_speed > 0 ? max_joint_speed : chain.joints[i].max_velocity;
    }
    guard = std::make_unique<SafetyGuard>(chain, magnets, scene.control.params.model, limits);
    auto r = testing::MakeChannelPair(), s = testing::MakeChannelPair();
    std::unique_ptr<DatagramChannel> arm_ch = std::move(r.a), cap_ch = std::move(s.a),
                                     ctl_robot = std::move(r.b);
    if (to_controller) {
      arm_ch = std::make_unique<FaultInjectingChannel>(std::move(arm_ch), *to_controller);
      FaultSpec cs = *to_controller;
      cs.seed += 1000;
      cap_ch = std::make_unique<FaultInjectingChannel>(std::move(cap_ch), cs);
    }
    if (to_arm) ctl_robot = std::make_unique<FaultInjectingChannel>(std::move(ctl_robot), *to_arm);
    arm = std::make_unique<PacketPort>(std::move(arm_ch), "arm", nullptr);
    capsule = std::make_unique<PacketPort>(std::move(cap_ch), "capsule", nullptr);
    robot = std::make_unique<UdpRobotLink>(std::move(ctl_robot), &events);
    sensor = std::make_unique<UdpSensorLink>(std::move(s.b), &events);
    server = std::make_unique<ControlServer>(node.get(), guard.get(), robot.get(), sensor.get(),
                                             &events, options);
    thread = std::thread([this] { exit = server->Run(); });
  }
  static ControlServerOptions Options() {
    ControlServerOptions o;
    o.robot_timeout = 0.5, o.start_timeout = 5, o.sensor_wait = 0.02, o.sensor_timeout = 0.05;
    return o;
  }
  ~Session() {
    if (thread.joinable()) {
      Bye();
      thread.join();
    }
  }
  void Bye() {
    Packet p;
    p.header.type = MessageType::kBye;
    arm->Send(&p);
  }
  ServerExit Join() {
    thread.join();
    return exit;
  }

  // The capsule's scripted path: along the sine's start, a deterministic wobble as "noise".
  static controller::CapsuleMessage Sample(int k) {
    controller::CapsuleMessage m;
    m.kind = controller::CapsuleMessage::Kind::kPose;
    m.pose.time = 0.01 * k;
    m.pose.p_c = Eigen::Vector3d(0.2 + 1e-4 * k, 0.002 * std::sin(0.7 * k), 0.02);
    m.pose.h_c = Eigen::Vector3d(1, 0.05 * std::cos(0.3 * k), 0).normalized();
    return m;
  }
  void SendSample(int k) {
    Packet p;
    CapsuleMessageToPacket(Sample(k), &p);
    capsule->Send(&p);
  }
  // Sends the state of tick k; returns the answer's targets (false: none within wait_s).
  bool Tick(int k, const Eigen::VectorXd& q, JointTargets* answer, double wait_s = 0.5) {
    Packet p;
    p.header.type = MessageType::kJointState;
    p.header.time = 0.01 * k;
    SetJoints(q, &p.joint_state.joint_count, &p.joint_state.q);
    arm->Send(&p);
    const std::uint32_t seq = p.header.sequence;
    Packet in;
    const double deadline = MonotonicSeconds() + wait_s;
    while (arm->Receive(&in, deadline - MonotonicSeconds())) {
      if (in.header.type == MessageType::kJointTargets && in.targets.reply_to == seq) {
        *answer = in.targets;
        return true;
      }
    }
    return false;
  }
  void WaitForHellos() {
    Packet p;
    ASSERT_TRUE(arm->Receive(&p, 5.0));
    ASSERT_EQ(p.header.type, MessageType::kHello);
    ASSERT_TRUE(capsule->Receive(&p, 5.0));
    ASSERT_EQ(p.header.type, MessageType::kHello);
  }
};

TEST(ControlServer, TargetsEqualTheInProcessNodeBitForBit) {
  Session s;
  s.WaitForHellos();
  Eigen::VectorXd q = s.scene.arm.q0;
  int compared = 0;
  for (int k = 0; k < 60; ++k) {
    s.SendSample(k);
    JointTargets t;
    ASSERT_TRUE(s.Tick(k, q, &t)) << k;
    const controller::ControlOutput& ref = s.reference->Step(Session::Sample(k), q);
    ASSERT_EQ(static_cast<int>(t.joint_count), ref.q_cmd.size());
    EXPECT_EQ(t.status, static_cast<int>(ref.status)) << k;
    EXPECT_EQ(0, std::memcmp(t.q_cmd.data(), ref.q_cmd.data(), sizeof(double) * ref.q_cmd.size()))
        << "tick " << k;
    EXPECT_EQ(0, std::memcmp(t.force.data(), ref.wrench.force.data(), 24)) << k;
    EXPECT_EQ(0, std::memcmp(t.p_filtered.data(), ref.pose.p.data(), 24)) << k;
    EXPECT_STREQ(t.message.data(), ref.message);
    // a truth-noise node has no estimator: the targets say so (sensors mode: serve_cli_test)
    EXPECT_EQ(t.estimate_status, JointTargets::kNoEstimate);
    ++compared;
    // an imperfect servo: the arm lags its targets by a third of the step
    const Eigen::VectorXd q_cmd = GetJoints(t.joint_count, t.q_cmd);
    q = q + (q_cmd - q) * (2.0 / 3.0);
  }
  EXPECT_EQ(compared, 60);
  s.Bye();
  EXPECT_EQ(s.Join(), ServerExit::kBye);
  EXPECT_EQ(s.server->stats().steps, 60u);
  EXPECT_EQ(s.server->stats().speed_clamps + s.server->stats().force_holds, 0u);
  EXPECT_EQ(s.events.count(EventKind::kPacketLost) + s.events.count(EventKind::kPacketDropped), 0u);
}

// What the capsule electronics would read with the capsule magnet centre at p_WCm, heading h_W
// and the EPM where forward kinematics of q puts it: the same field model as sim/hall_sensor.cc
// (the EPM's exact cylinder field in each triplet's axes plus the capsule magnet's own field, the
// estimator's calibration), without noise; the IMU at rest (+g up, no rotation).
controller::SensorFrame SensorsAt(const sim::Scene& scene, const controller::KinematicChain& chain,
                                  const Eigen::VectorXd& q, double t, const Eigen::Vector3d& p_WCm,
                                  const Eigen::Vector3d& h_W) {
  const controller::CapsuleEstimatorParams params = sim::MakeSceneEstimatorParams(scene);
  const Eigen::Isometry3d X_WE = controller::CalcEpmPose(chain, q);
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), h_W).toRotationMatrix();
  X_WC.translation() = p_WCm - X_WC.linear() * params.p_CCm_C;
  controller::SensorFrame f;
  f.time = t;
  for (int k = 0; k < controller::kHallTriplets; ++k) {
    const controller::HallMount& h = params.hall[k];
    const Eigen::Vector3d p_WH = X_WC * h.p_CH_C;
    const Eigen::Vector3d B_W =
        X_WE.linear() * magnetics::CalcCylinderField(scene.epm, X_WE.inverse() * p_WH);
    f.B_Hk[k] = h.R_CH.transpose() * (X_WC.linear().transpose() * B_W) + h.B_residual_H;
  }
  f.accel_I = params.R_CI.transpose() * (X_WC.linear().transpose() * -scene.physics.gravity);
  return f;
}

// Sensors mode: the targets carry the estimate the step stood on (protocol v2), bit for bit the
// in-process node's (status and pose), with q_cmd equal too; the Eigen-only build's counterpart of
// serve_cli_test's sensors-mode lock-step run.
TEST(ControlServer, SensorsModeTargetsCarryTheInProcessEstimateBitForBit) {
  Session s(sim::LoadScene(std::string(CAPSIM_SOURCE_DIR) + "/scenes/sine.yaml",
                           {"localization.mode=sensors"}));
  s.WaitForHellos();
  Eigen::VectorXd q = s.scene.arm.q0;
  int ok = 0;
  for (int k = 0; k < 40; ++k) {
    const Eigen::Vector3d p(0.2 + 1e-4 * k, 0.002 * std::sin(0.3 * k), 0.02);
    const Eigen::Vector3d h = Eigen::Vector3d(1, 0.05 * std::cos(0.2 * k), 0).normalized();
    controller::CapsuleMessage m;
    m.kind = controller::CapsuleMessage::Kind::kSensors;
    m.sensors = SensorsAt(s.scene, s.chain, q, 0.01 * k, p, h);
    Packet sample;
    CapsuleMessageToPacket(m, &sample);
    s.capsule->Send(&sample);
    JointTargets t;
    ASSERT_TRUE(s.Tick(k, q, &t)) << k;
    const controller::ControlOutput& ref = s.reference->Step(m, q);
    const controller::CapsuleEstimate* e = s.reference->estimate();
    ASSERT_NE(e, nullptr);
    ASSERT_EQ(t.estimate_status, static_cast<int>(e->status)) << k;
    if (e->status == controller::EstimatorStatus::kOk) {
      ++ok;
      EXPECT_EQ(0, std::memcmp(t.estimate_p.data(), e->pose.p_c.data(), 24)) << k;
      EXPECT_EQ(0, std::memcmp(t.estimate_h.data(), e->pose.h_c.data(), 24)) << k;
    } else {
      EXPECT_TRUE(std::isnan(t.estimate_p[0])) << k;
    }
    EXPECT_EQ(t.status, static_cast<int>(ref.status)) << k;
    EXPECT_EQ(0, std::memcmp(t.q_cmd.data(), ref.q_cmd.data(), sizeof(double) * ref.q_cmd.size()))
        << k;
    q = q + (GetJoints(t.joint_count, t.q_cmd) - q) * (2.0 / 3.0);
  }
  // noise-free frames of a capsule under the EPM: the estimator accepts them (else the
  // comparison above would only have seen NaN poses)
  EXPECT_GE(ok, 30);
  s.Bye();
  EXPECT_EQ(s.Join(), ServerExit::kBye);
}

TEST(ControlServer, StatesBetweenControlTicksGetTheLastTargetsAgain) {
  Session s;
  s.WaitForHellos();
  const Eigen::VectorXd q = s.scene.arm.q0;
  // an arm cycling at 2.5 ms, four states per 10 ms control period (as MXT streams faster than
  // the controller): only the state at each tick steps
  int steps = 0;
  for (int i = 0; i < 40; ++i) {
    const double t = 0.0025 * i;
    if (i % 4 == 0) s.SendSample(i / 4);
    Packet p;
    p.header.type = MessageType::kJointState;
    p.header.time = t;
    SetJoints(q, &p.joint_state.joint_count, &p.joint_state.q);
    s.arm->Send(&p);
    Packet in;
    ASSERT_TRUE(s.arm->Receive(&in, 0.5));
    ASSERT_EQ(in.targets.reply_to, p.header.sequence);
    if (!(in.targets.flags & JointTargets::kNoStep)) ++steps;
  }
  EXPECT_EQ(steps, 10);
  s.Bye();
  EXPECT_EQ(s.Join(), ServerExit::kBye);
  EXPECT_EQ(s.server->stats().repeats, 30u);
}

TEST(ControlServer, LossDuplicatesReorderingAndGarbageAreSurvivedCountedAndLogged) {
  FaultSpec in;
  in.drop = 0.08, in.duplicate = 0.08, in.reorder = 0.08, in.corrupt = 0.05, in.seed = 7;
  FaultSpec out = in;
  out.seed = 99;
  // ~20% of samples and states lost or late here: 5 in a row (the default 50 ms sensor timeout)
  // happen within 200 ticks, so this test allows 20 ticks; the stop has its own test below
  ControlServerOptions o = Session::Options();
  o.sensor_timeout = 0.2;
  Session s(&in, &out, 0, o);
  // hellos may be lost too: wait for whichever arrives
  Packet p;
  s.arm->Receive(&p, 1.0);
  Eigen::VectorXd q = s.scene.arm.q0;
  int answered = 0;
  for (int k = 0; k < 200; ++k) {
    s.SendSample(k);
    JointTargets t;
    if (s.Tick(k, q, &t, 0.05)) {
      ++answered;
      ASSERT_EQ(static_cast<int>(t.joint_count), s.chain.dof());
      for (int i = 0; i < s.chain.dof(); ++i) ASSERT_TRUE(std::isfinite(t.q_cmd[i]));
      q = GetJoints(t.joint_count, t.q_cmd);
    }
  }
  s.Bye();
  s.Bye();  // the bye may be lost as well
  s.Bye();
  const ServerExit exit = s.Join();
  EXPECT_TRUE(exit == ServerExit::kBye || exit == ServerExit::kRobotSilent);
  EXPECT_GT(answered, 120);  // most ticks are answered
  EXPECT_LT(answered, 200);  // and some are not (lost on the way there or back)
  const LinkStats& r = s.robot->stats();
  EXPECT_GT(r.lost, 0u);
  EXPECT_GT(r.duplicates + r.reordered, 0u);
  EXPECT_GT(r.malformed() + s.sensor->stats().malformed(), 0u);
  EXPECT_GT(s.events.count(EventKind::kPacketLost), 0u);
  EXPECT_GT(s.events.count(EventKind::kDuplicate) + s.events.count(EventKind::kReordered), 0u);
  EXPECT_GT(s.events.count(EventKind::kPacketDropped), 0u);
  EXPECT_GT(s.events.count(EventKind::kSensorStale), 0u);  // lost samples: targets repeated
  EXPECT_FALSE(s.server->stats().stopped) << s.events.Summary();
}

TEST(ControlServer, SilentArmEndsTheSession) {
  ControlServerOptions o = Session::Options();
  o.robot_timeout = 0.2;
  Session s(nullptr, nullptr, 0, o);
  s.WaitForHellos();
  const Eigen::VectorXd q = s.scene.arm.q0;
  for (int k = 0; k < 5; ++k) {
    s.SendSample(k);
    JointTargets t;
    ASSERT_TRUE(s.Tick(k, q, &t));
  }
  const double t0 = MonotonicSeconds();
  EXPECT_EQ(s.Join(), ServerExit::kRobotSilent);  // the arm said nothing more
  EXPECT_GE(MonotonicSeconds() - t0, 0.15);
  EXPECT_EQ(s.events.count(EventKind::kPeerSilent), 1u);
}

TEST(ControlServer, LostSensorDataStopsCleanlyAndHolds) {
  Session s;
  s.WaitForHellos();
  Eigen::VectorXd q = s.scene.arm.q0;
  JointTargets t, held;
  for (int k = 0; k < 20; ++k) {
    s.SendSample(k);
    ASSERT_TRUE(s.Tick(k, q, &t));
    q = GetJoints(t.joint_count, t.q_cmd);
  }
  const JointTargets last_good = t;
  // the capsule goes silent: repeats within the sensor timeout (5 ticks), then the stop
  int stopped_at = -1;
  for (int k = 20; k < 40; ++k) {
    ASSERT_TRUE(s.Tick(k, q, &t)) << k;
    if ((t.flags & JointTargets::kStopped) && stopped_at < 0) stopped_at = k;
    // holding: never a new target while the sensors are silent
    EXPECT_EQ(0, std::memcmp(t.q_cmd.data(), last_good.q_cmd.data(), sizeof t.q_cmd)) << k;
  }
  EXPECT_GE(stopped_at, 25);
  EXPECT_LE(stopped_at, 27);
  EXPECT_EQ(t.status, static_cast<int>(controller::ControlStatus::kInvalidInput));
  EXPECT_NE(std::string(t.message.data()).find("sensor"), std::string::npos);
  // samples coming back do not restart the arm: the stop latches
  s.SendSample(40);
  ASSERT_TRUE(s.Tick(40, q, &t));
  EXPECT_TRUE(t.flags & JointTargets::kStopped);
  s.Bye();
  s.Join();
  EXPECT_TRUE(s.server->stats().stopped);
  EXPECT_EQ(s.events.count(EventKind::kSensorLost), 1u);
  EXPECT_GE(s.events.count(EventKind::kSensorStale), 4u);
}

TEST(ControlServer, SafetySpeedLimitClampsEveryStep) {
  const double limit = 0.002;  // rad/s, far below what the controller asks for at start
  Session s(nullptr, nullptr, limit);
  s.WaitForHellos();
  Eigen::VectorXd q = s.scene.arm.q0, prev = q;
  for (int k = 0; k < 30; ++k) {
    s.SendSample(k);
    JointTargets t;
    ASSERT_TRUE(s.Tick(k, q, &t));
    q = GetJoints(t.joint_count, t.q_cmd);
    // 1e-9 relative: the guard's own tolerance (safety_guard.h)
    EXPECT_LE((q - prev).cwiseAbs().maxCoeff(), limit * 0.01 * (1 + 1e-9)) << k;
    prev = q;
  }
  s.Bye();
  s.Join();
  EXPECT_GT(s.server->stats().speed_clamps, 0u);
  EXPECT_EQ(s.events.count(EventKind::kSpeedLimit), s.server->stats().speed_clamps);
}

}  // namespace
}  // namespace capsim::hardware
