#pragma once
// The run loop: steps a World for the scene's duration, asks a control hook for joint targets once
// per control tick, and logs rows at the scene's log rate. The open-loop hook follows Scene::script
// (joint waypoints, or EPM-centre waypoints solved by IK with the initial EPM orientation held,
// interpolated linearly in joint space between the solved waypoints); the closed-loop controller
// (sim/closed_loop.h) plugs in as another ControlHook.
//
// Outputs (written as *.tmp, renamed when complete, so a reader never sees half a file):
//   DIR/log.csv       one header line "name [unit]" per column, then one row per log tick
//   DIR/summary.json  simulated time, wall time, real-time factor, steps, status, final state hash
// A run that fails a state check stops there; its log (up to the failure) and summary are kept.
#include <cstdint>
#include <functional>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "scene/scene.h"
#include "sim/world.h"

namespace capsim::sim {

// Called once per control tick with the world after the last step; returns joint targets (rad).
using ControlHook = std::function<Eigen::VectorXd(const World& world)>;

struct RunOptions {
  ControlHook hook;           // empty: the scene's script (open loop)
  double control_period = 0;  // s between hook calls; 0: every physics step
  std::string out_dir;        // empty: no files
  WorldOptions world;
  // Extensions (the closed loop, sim/closed_loop.h); each may be empty.
  std::vector<std::string> extra_columns;              // more log.csv columns, "name [unit]"
  std::function<void(std::vector<double>*)> extra_row;  // appends their values at each log row
  // Called after every successful step; a non-empty return stops the run with that status.
  std::function<std::string(const World& world)> after_step;
  std::function<void(nlohmann::json* summary)> extend_summary;  // adds keys to summary.json
};

struct RunSummary {
  double simulated_time = 0;  // s
  double wall_time = 0;       // s
  double real_time_factor = 0;  // simulated / wall
  std::int64_t steps = 0;
  bool ok = true;
  std::string status;         // "ok" or the failing check's message
  std::uint64_t state_hash = 0;
};

// Joint targets of Scene::script at time t (held before the first and after the last waypoint).
// For EPM scripts the waypoints are solved once by IK; throws SceneError naming the waypoint if one
// is unreachable.
class ScriptHook {
 public:
  ScriptHook(const Scene& scene, const controller::KinematicChain& chain);
  Eigen::VectorXd operator()(double t) const;

 private:
  std::vector<double> times_;
  std::vector<Eigen::VectorXd> q_;
};

// Builds the world from the scene (arm from `arm`, may be null) and runs it. Throws SceneError on an
// inconsistent scene and std::runtime_error if the output files cannot be written.
RunSummary RunScene(const Scene& scene, const ArmModel* arm, const RunOptions& options);

}  // namespace capsim::sim
