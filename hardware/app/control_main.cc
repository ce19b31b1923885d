// capsim-control: the controller of the hardware build. Loads a scene's arm (URDF), control,
// trajectory and localization sections, talks to the arm (joint states in, joint targets out)
// and to the capsule electronics (samples in) over UDP (hardware/protocol.h), and runs the same
// controller::ControlNode the simulator runs in process, behind the safety guard.
//
//   capsim-control SCENE [--set key=value]... --robot-port P --sensor-port Q [--host H]
//                  [--timeout S] [--start-timeout S] [--sensor-timeout S] [--sensor-wait S]
//                  [--max-force N] [--max-joint-speed RAD_S] [--events FILE]
//
// Exit codes: 0 the arm side ended the session; 1 the session failed (the arm went silent or never
// started, or the controller stopped on lost sensor data); 2 bad input (one line on stderr,
// nothing on stdout, no files).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/cli_checks.h"
#include "common/input_error.h"
#include "hardware/control_server.h"
#include "hardware/event_log.h"
#include "hardware/links.h"
#include "hardware/safety_guard.h"
#include "scene/scene_chain.h"
#include "scene/scene_control_node.h"
#include "scene/scene_loader.h"

namespace {

using capsim::hardware::ControlServer;
using capsim::hardware::ControlServerOptions;
using capsim::hardware::EventLog;
using capsim::hardware::SafetyGuard;
using capsim::hardware::SafetyLimits;
using capsim::hardware::ServerExit;

struct Args {
  std::string scene;
  std::vector<std::string> sets;
  std::string host = "127.0.0.1";
  int robot_port = 0, sensor_port = 0;
  ControlServerOptions server;
  double max_force = 0;        // 0: 2 x control.max_force
  double max_joint_speed = 0;  // 0: the arm's limits (arm.joint_speed_limit / URDF)
  std::string events;
};

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

int Run(const Args& args) {
  capsim::sim::Scene scene;
  try {
    scene = capsim::sim::LoadScene(args.scene, args.sets);
  } catch (const capsim::sim::SceneError& e) {
    throw BadInput(e.what());
  }
  if (scene.trajectory.type == capsim::sim::TrajectorySpec::Type::kNone) {
    throw BadInput(scene.file + ": trajectory: capsim-control needs a scene with a trajectory");
  }
  if (scene.arm.urdf.empty()) throw BadInput(scene.file + ": arm: capsim-control needs an arm");
  std::unique_ptr<capsim::controller::ControlNode> node;
  capsim::controller::KinematicChain chain;
  try {
    chain = capsim::sim::LoadSceneChain(scene);
    node = capsim::sim::MakeSceneControlNode(scene, chain);
  } catch (const capsim::sim::SceneError& e) {
    throw BadInput(e.what());
  }
  SafetyLimits limits;
  limits.dt = node->dt();
  limits.max_joint_speed.resize(chain.dof());
  for (int i = 0; i < chain.dof(); ++i) {
    limits.max_joint_speed[i] = args.max_joint_speed > 0
                                    ? std::min(args.max_joint_speed, chain.joints[i].max_velocity)
                                    : chain.joints[i].max_velocity;
  }
  const double loop_max_force = scene.control.params.max_force;
  limits.max_force = args.max_force > 0 ? args.max_force
                     : std::isfinite(loop_max_force) && loop_max_force < 1e299 ? 2 * loop_max_force
                                                                               : 1e300;
  const std::string why = SafetyGuard::Validate(chain, limits);
  if (!why.empty()) throw BadInput(why);
  capsim::magnetics::MagnetPair magnets;
  magnets.epm = scene.epm;
  magnets.capsule = scene.capsule.magnet;
  magnets.exact_axial_nodes = scene.magnetics.exact_axial_nodes;
  magnets.exact_azimuthal_nodes = scene.magnetics.exact_azimuthal_nodes;
  const SafetyGuard guard(chain, magnets, scene.control.params.model, limits);

  EventLog events;
  std::string error;
  auto robot = capsim::hardware::UdpRobotLink::Connect(args.host, args.robot_port, &events, &error);
  if (!robot) throw BadInput("--robot-port: " + error);
  auto sensor = capsim::hardware::UdpSensorLink::Connect(args.host, args.sensor_port, &events, &error);
  if (!sensor) throw BadInput("--sensor-port: " + error);
  if (!args.events.empty() && !events.Open(args.events, &error)) throw BadInput("--events: " + error);

  ControlServer server(node.get(), &guard, robot.get(), sensor.get(), &events, args.server);
  const ServerExit exit = server.Run();
  const capsim::hardware::ServerStats& s = server.stats();
  std::printf("session: %s; %llu joint states, %llu control steps, %llu repeats, %llu capsule "
              "samples; safety: %llu speed clamps, %llu force holds%s\n",
              capsim::hardware::ServerExitName(exit), static_cast<unsigned long long>(s.states),
              static_cast<unsigned long long>(s.steps), static_cast<unsigned long long>(s.repeats),
              static_cast<unsigned long long>(s.samples),
              static_cast<unsigned long long>(s.speed_clamps),
              static_cast<unsigned long long>(s.force_holds),
              s.stopped ? ", stopped on lost sensor data" : "");
  const auto& r = robot->stats();
  const auto& c = sensor->stats();
  std::printf("links: robot %llu sent, %llu received, %llu malformed, %llu lost, %llu duplicate, "
              "%llu reordered; sensor %llu received, %llu malformed, %llu lost, %llu duplicate, "
              "%llu reordered\n",
              static_cast<unsigned long long>(r.sent), static_cast<unsigned long long>(r.datagrams),
              static_cast<unsigned long long>(r.malformed()), static_cast<unsigned long long>(r.lost),
              static_cast<unsigned long long>(r.duplicates),
              static_cast<unsigned long long>(r.reordered),
              static_cast<unsigned long long>(c.datagrams),
              static_cast<unsigned long long>(c.malformed()), static_cast<unsigned long long>(c.lost),
              static_cast<unsigned long long>(c.duplicates),
              static_cast<unsigned long long>(c.reordered));
  std::printf("events: %s\n", events.Summary().c_str());
  return exit == ServerExit::kBye && !s.stopped ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"capsim-control: the CapSim controller for a real arm (or capsim serve) over UDP"};
  Args args;
  app.add_option("SCENE", args.scene, "scene file (YAML): arm, control, trajectory, localization")
      ->required();
  app.add_option("--set", args.sets, "override one scene value, key.path=value (repeatable)")
      ->type_size(1)
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--host", args.host, "host of the arm and capsule endpoints (IPv4 or name)");
  app.add_option("--robot-port", args.robot_port, "UDP port of the arm's joint streaming")
      ->required()
      ->check(CLI::Range(1, 65535));
  app.add_option("--sensor-port", args.sensor_port, "UDP port of the capsule's sensor stream")
      ->required()
      ->check(CLI::Range(1, 65535));
  app.add_option("--timeout", args.server.robot_timeout,
                 "s without a joint state (after the first) before giving up")
      ->check(capsim::cli_checks::Positive());
  app.add_option("--start-timeout", args.server.start_timeout, "s to wait for the first joint state")
      ->check(capsim::cli_checks::Positive());
  app.add_option("--sensor-timeout", args.server.sensor_timeout,
                 "s (sample time) without a fresh capsule sample before the clean stop")
      ->check(capsim::cli_checks::Positive());
  app.add_option("--sensor-wait", args.server.sensor_wait,
                 "s a control step waits for its capsule sample")
      ->check(capsim::cli_checks::NonNegative());
  app.add_option("--max-force", args.max_force,
                 "N: refuse steps that raise the predicted capsule force above it (default 2 x control.max_force)")
      ->check(capsim::cli_checks::Positive());
  app.add_option("--max-joint-speed", args.max_joint_speed,
                 "rad/s cap on every joint's target rate (default: the arm's limits)")
      ->check(capsim::cli_checks::Positive());
  app.add_option("--events", args.events, "write the event log (CSV) here");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "capsim-control: " << capsim::OneLine(e.what()) << "\n";
    return 2;
  }
  try {
    return Run(args);
  } catch (const BadInput& e) {
    std::cerr << "capsim-control: " << capsim::OneLine(e.what()) << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "capsim-control: internal error: " << capsim::OneLine(e.what()) << "\n";
    return 3;
  }
}
