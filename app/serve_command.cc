// `capsim serve SCENE --robot-port P --sensor-port Q [--lock-step|--real-time] --out DIR`: the
// simulator plays the arm and the capsule electronics for capsim-control over loopback UDP
// (sim/remote_endpoint.h): the scene's closed loop with the controller out of process. Writes
// what `capsim run` writes for one trial (DIR/log.csv, DIR/summary.json) plus DIR/events.csv
// (watchdog, link drops, sequence gaps) and DIR/hardware.json (link counters, round trips).
// Bad input: exit 2, nothing on stdout, no files; a stopped run (e.g. the watchdog held the arm
// for control.failure_time, or capsim-control never connected): exit 1 after writing its files.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "common/cli_checks.h"
#include "app/command_registry.h"
#include "app/scene_options.h"
#include "sim/closed_loop.h"
#include "sim/remote_endpoint.h"
#include "scene/scene_chain.h"

namespace capsim::app {
namespace {

struct ServeArgs {
  SceneArgs scene;
  std::string out;
  long long seed = -1;
  sim::RemoteEndpointOptions remote;
  bool real_time = false;
  bool lock_step = false;
};

nlohmann::json LinkJson(const hardware::LinkStats& s) {
  nlohmann::json j;
  j["sent"] = s.sent;
  j["datagrams"] = s.datagrams;
  j["accepted"] = s.accepted;
  j["duplicates"] = s.duplicates;
  j["reordered"] = s.reordered;
  j["lost"] = s.lost;
  nlohmann::json dropped;
  for (int k = 1; k < static_cast<int>(hardware::DecodeStatus::kCount); ++k) {
    dropped[hardware::DecodeStatusName(static_cast<hardware::DecodeStatus>(k))] = s.dropped[k];
  }
  j["dropped"] = dropped;
  return j;
}

double Percentile(std::vector<double> x, double q) {
  if (x.empty()) return 0;
  std::sort(x.begin(), x.end());
  return x[std::min(x.size() - 1, static_cast<std::size_t>(q * (x.size() - 1) + 0.5))];
}

void Serve(const ServeArgs& args) {
  if (args.real_time && args.lock_step) throw UsageError("--lock-step, --real-time: expected one of them");
  sim::Scene scene = LoadSceneArgs(args.scene);
  if (args.seed >= 0) scene.run.seed = static_cast<std::uint64_t>(args.seed);
  if (scene.trajectory.type == sim::TrajectorySpec::Type::kNone) {
    throw UsageError(scene.file + ": trajectory: capsim serve needs a closed-loop scene");
  }
  if (scene.arm.urdf.empty()) throw UsageError(scene.file + ": arm: capsim serve needs an arm");
  if (args.remote.robot_port == args.remote.sensor_port) {
    throw UsageError("--sensor-port: expected a port other than --robot-port");
  }
  sim::ArmModel arm;
  arm.chain = sim::LoadSceneChain(scene);
  sim::RemoteEndpointOptions options = args.remote;
  options.lock_step = !args.real_time;
  hardware::EventLog events;
  std::unique_ptr<sim::RemoteEndpoint> endpoint;
  try {
    endpoint = std::make_unique<sim::RemoteEndpoint>(options, arm.chain.dof(), &events);
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());  // a port in use or out of range, --resend past its rule
  }
  const std::filesystem::path dir(args.out);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw UsageError("--out: cannot create " + args.out + " (" + ec.message() + ")");
  std::string error;
  if (!events.Open((dir / "events.csv").string(), &error)) throw UsageError("--out: " + error);

  sim::ClosedLoopResult result;
  std::string failure;
  try {
    result = sim::RunClosedLoop(scene, arm, args.out, {}, {}, endpoint.get());
    if (!result.run.ok) failure = "run stopped: " + result.run.status;
  } catch (const sim::SceneError& e) {
    throw UsageError(e.what());
  } catch (const std::runtime_error& e) {
    failure = e.what();  // capsim-control never connected
  }
  const sim::RemoteStats stats = endpoint->stats();
  const nlohmann::json robot = LinkJson(endpoint->robot_link());
  const nlohmann::json sensor = LinkJson(endpoint->sensor_link());
  endpoint.reset();  // bye to capsim-control
  events.Log(hardware::EventKind::kStop, result.run.simulated_time,
             failure.empty() ? "run complete" : failure);

  nlohmann::json hw;
  hw["mode"] = options.lock_step ? "lock-step" : "real-time";
  hw["ticks"] = stats.ticks;
  hw["answered"] = stats.answered;
  hw["watchdog_ticks"] = stats.watchdog_ticks;
  hw["stale_answers"] = stats.stale_answers;
  hw["resends"] = stats.resends;
  hw["round_trip_median_s"] = Percentile(stats.round_trip_s, 0.5);
  hw["round_trip_p99_s"] = Percentile(stats.round_trip_s, 0.99);
  hw["robot_link"] = robot;
  hw["sensor_link"] = sensor;
  hw["events"] = events.Summary();
  {
    std::ofstream f(dir / "hardware.json");
    f << hw.dump(2) << "\n";
    f.close();
    if (!f) throw UsageError("--out: cannot write " + (dir / "hardware.json").string() + " (is the disk full?)");
  }
  const nlohmann::json m = sim::MetricsJson(result.samples);
  if (m.contains("lateral_deviation_mean_mm")) {
    std::printf("%s: %zu samples: lateral deviation %.3f +- %.3f mm, max %.3f mm; heading error "
                "%.4f +- %.4f rad, max %.4f rad\n",
                options.lock_step ? "lock-step" : "real-time", result.samples.lateral_m.size(),
                m["lateral_deviation_mean_mm"].get<double>(), m["lateral_deviation_std_mm"].get<double>(),
                m["lateral_deviation_max_mm"].get<double>(), m["heading_error_mean_rad"].get<double>(),
                m["heading_error_std_rad"].get<double>(), m["heading_error_max_rad"].get<double>());
  } else {
    std::printf("%s: 0 samples after the start-up transient: no deviation figures\n",
                options.lock_step ? "lock-step" : "real-time");
  }
  std::printf("ticks %llu, answered %llu, watchdog %llu; round trip median %.3g ms; events: %s\n",
              static_cast<unsigned long long>(stats.ticks),
              static_cast<unsigned long long>(stats.answered),
              static_cast<unsigned long long>(stats.watchdog_ticks),
              1e3 * hw["round_trip_median_s"].get<double>(), events.Summary().c_str());
  // only what was written: a run that never started (no controller) has no summary
  if (std::filesystem::exists(dir / "summary.json"))
    std::printf("results: %s\n", (dir / "summary.json").string().c_str());
  std::fflush(stdout);
  if (!failure.empty()) throw RunFailure(failure);
  // the scene's expect: bounds, as `capsim run --trials 1` checks them (same exit code)
  const std::vector<std::string> failed = sim::CheckExpect(scene, m);
  for (const std::string& f : failed) std::fprintf(stderr, "capsim: bound failed: %s\n", f.c_str());
  if (!failed.empty()) throw RunFailure(std::to_string(failed.size()) + " expect bound(s) failed");
}

CommandRegistration registration([](CLI::App& app) {
  auto args = std::make_shared<ServeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "serve", "Play the arm and the capsule for capsim-control over UDP (the scene's closed loop, controller out of process)");
  AddSceneArgs(cmd, &args->scene);
  cmd->add_option("--robot-port", args->remote.robot_port, "UDP port of the arm's joint streaming")
      ->required()
      ->check(CLI::Range(1, 65535));
  cmd->add_option("--sensor-port", args->remote.sensor_port, "UDP port of the capsule's samples")
      ->required()
      ->check(CLI::Range(1, 65535));
  cmd->add_option("--host", args->remote.host, "address to bind (default 127.0.0.1)");
  cmd->add_flag("--lock-step", args->lock_step, "wait for each tick's targets (deterministic; default)");
  cmd->add_flag("--real-time", args->real_time, "pace to the wall clock, use the newest targets");
  cmd->add_option("--timeout", args->remote.timeout, "watchdog: s without targets before holding")
      ->check(cli_checks::Positive());
  cmd->add_option("--resend", args->remote.resend_interval,
                  "lock-step: s between re-sends of a tick's sample and state while its targets have not come "
                  "(default 0.05; at most a quarter of --timeout and of capsim-control's --robot-timeout)")
      ->check(cli_checks::Positive());
  cmd->add_option("--stall", args->remote.stall_timeout,
                  "real time: s without fresh targets after which the arm holds for the rest of the session (default 0.25)")
      ->check(cli_checks::Positive());
  cmd->add_option("--connect-timeout", args->remote.connect_timeout,
                  "s to wait for capsim-control's hello")
      ->check(cli_checks::Positive());
  cmd->add_option("--seed", args->seed, "noise seed (default: the scene's run.seed)")
      ->check(cli_checks::NonNegative());
  cmd->add_option("--out", args->out, "output directory")->required();
  cmd->callback([args] { Serve(*args); });
});

}  // namespace
}  // namespace capsim::app
