#pragma once
// The closed loop in the simulator: each control tick the true capsule magnet
// position is read from the World, Gaussian noise of std localization.noise is added per axis
// (the paper's truth-plus-noise simulation; the heading is passed true), and controller::ControlLoop
// turns it and the measured joints into joint targets for the arm's servo. Physics runs at
// physics.dt, control at control.rate (sim/run_open_loop.h's ControlHook).
//
// The run stops, keeping its log, when a failing controller status (joint-limit, weak-coupling,
// invalid-input, invalid-config) lasts control.failure_time: the status names the cause.
//
// Metrics, as the paper measures them (Section IV): the lateral deviation |d| of the true capsule
// magnet centre from the path (controller::Trajectory::LateralDeviation: along the path's fixed
// lateral axis for the line and the sine) and the heading error (angle between the capsule
// heading projected on the barrier plane and the path heading there), sampled at every control
// tick with trajectory.start_time + trajectory.transient <= t <= the path's end time; mean,
// population std and max. Plus the largest |magnetic force| on the capsule and |barrier contact
// force| over all physics steps, simulated and wall time and the real-time factor.
//
// localization.mode sensors: instead of truth plus noise, the capsule electronics are simulated
// (sim/capsule_sensors.h: two Hall triplets and an IMU, sampled after every physics step at their
// rates) and the control tick sends their raw SensorFrame; the controller's estimator
// (controller/capsule_estimator.h) turns it into the pose, and holds the arm when it cannot.
// Sensor noise streams are derived from the seed, so the truth-noise path is unchanged.
// summary.json gains estimate_position_error_{mean,std,max}_mm and
// estimate_heading_error_{mean,std,max}_rad (the estimate given to the controller against the
// truth over the metric window; truth-noise: the noisy position and the true heading) and
// estimate_rejected_ticks.
//
// Extra log.csv columns (after the open-loop ones), from the last control tick:
//   true_x/y/z [m], true_hx/hy/hz [1]   capsule magnet centre and heading (W)
//   est_x/y/z [m]                       position given to the controller (noisy truth, or the
//                                       estimator's; NaN when the estimate was rejected)
//   filt_x/y/z [m]                      the controller's filtered position
//   des_x/y/z [m], des_hx/hy/hz [1]     desired pose
//   lateral_deviation [m] (signed, left of the path positive), heading_error [rad]
//   pred_fx/fy/fz [N]                   the controller's predicted force
//   control_status [code]               0 ok, 1 singular, 2 joint-limit, 3 force-limit,
//                                       4 weak-coupling, 5 invalid-input, 6 invalid-config
//   est_hx/hy/hz [1]                    heading given to the controller
//   estimator_status [code]             sensors mode: 0 ok, 1 invalid-sample, 2 saturated,
//                                       3 weak-field, 4 singular-plane, 5 no-convergence,
//                                       6 invalid-config; truth-noise: -1
//   est_position_error [m], est_heading_error [rad]   estimate against the truth
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "controller/control_node.h"
#include "sim/gaussian_noise.h"
#include "sim/run_open_loop.h"
#include "scene/scene.h"
#include "sim/world.h"

namespace capsim::sim {

class CapsuleSensors;

// The summary keys a scene's `expect:` may bound (also written to summary.json).
const std::vector<const char*>& SummaryKeys();

struct ClosedLoopSamples {
  std::vector<double> lateral_m;    // |lateral deviation| at each metric tick, m
  std::vector<double> heading_rad;  // heading error at each metric tick, rad
  // the pose estimate the controller got against the truth, at each metric tick where there was
  // one (sensors mode: the estimator's ok ticks): |p_est - p_true| (m) and the angle between the
  // estimated and true headings (rad)
  std::vector<double> estimate_position_m;
  std::vector<double> estimate_heading_rad;
  std::int64_t estimate_rejected_ticks = 0;  // sensors mode: metric ticks with a non-ok estimate
  double max_magnetic_force = 0;    // N
  double max_barrier_force = 0;     // N
  std::int64_t arm_contact_steps = 0;  // steps in which the arm or the EPM touched something
  double arm_contact_max_depth = 0;    // m
  // m: the capsule magnet's distance from the path's end point after the last step (pooled: the
  // largest over the trials); whether the capsule got there
  double path_end_distance = 0;
  double simulated_time = 0;        // s
  double wall_time = 0;             // s
};

// Pools trials: samples concatenated, maxima of maxima, times summed.
ClosedLoopSamples PoolSamples(const std::vector<ClosedLoopSamples>& trials);
// The SummaryKeys() values of these samples (plus metric_samples).
nlohmann::json MetricsJson(const ClosedLoopSamples& samples);
// One line per failed `expect:` bound of the scene ("expect.KEY: 6.1 > max 5.2 (FILE:LINE)"); a key
// missing from the summary (e.g. no samples) fails too.
std::vector<std::string> CheckExpect(const Scene& scene, const nlohmann::json& summary);

// The controller side of the loop, called once per control period with what the capsule side
// delivered and the measured joints; returns the controller's output (joint targets, status and
// the diagnostics the log records). In process by default (controller::ControlNode, below); the
// hardware path (capsim serve) puts a network peer, capsim-control, behind the same call.
class ControllerEndpoint {
 public:
  virtual ~ControllerEndpoint() = default;
  virtual const controller::ControlOutput& Tick(const controller::CapsuleMessage& message,
                                                const Eigen::VectorXd& q_meas) = 0;
  // The estimator's output of the last sensors-mode tick, when the endpoint can see it (in
  // process); nullptr otherwise.
  virtual const controller::CapsuleEstimate* estimate() const { return nullptr; }
};

// The loop's controller side in the simulator, for one trial (seeded by scene.run.seed): the
// noisy truth or the simulated sensors, the controller, the metrics' samples and the log's
// columns. RunClosedLoop drives it through RunScene; anything stepping a World itself (the Python
// module) calls Tick every control period (at steps 0, n, 2n, ... with n = control_period / dt,
// before the step, its targets set on the world) and AfterStep after every step.
class ClosedLoopController {
 public:
  // Throws SceneError on a scene without a trajectory or one the controller rejects. endpoint: the
  // controller side (nullptr: in process, scene/scene_control_node.h); it must outlive this.
  ClosedLoopController(const Scene& scene, const ArmModel& arm, ControllerEndpoint* endpoint = nullptr);
  ~ClosedLoopController();
  ClosedLoopController(const ClosedLoopController&) = delete;
  ClosedLoopController& operator=(const ClosedLoopController&) = delete;

  double control_period() const;  // s
  // The control tick: the capsule side's message from the world, the controller's joint targets.
  Eigen::VectorXd Tick(const World& world);
  // After every physics step: samples the sensors, updates the maxima; non-empty: why the loop
  // stops (a failing controller status that lasted control.failure_time).
  const std::string& AfterStep(const World& world);
  // The log's extra columns ("name [unit]", closed_loop.h's list) and their values at the last tick.
  static const std::vector<std::string>& Columns();
  void AppendRow(std::vector<double>* row) const;
  // summary.json's closed-loop keys; needs simulated_time_s and wall_time_s in *j.
  void ExtendSummary(nlohmann::json* j);

  // What the last tick saw and did (NaN before the first).
  struct TickState {
    const controller::ControlOutput* out = nullptr;  // null before the first tick
    controller::TrajectorySample desired;
    Eigen::Vector3d p_true, h_true, p_meas, h_meas;  // capsule magnet centre (m) and heading, W
    double est_status = -1, est_p_error = 0, est_h_error = 0;  // code; m; rad
    double lateral = 0, heading = 0;  // signed lateral deviation (m), heading error (rad)
  };
  const TickState& last_tick() const { return last_; }
  const ClosedLoopSamples& samples() const { return samples_; }
  // The simulated sensors in localization.mode sensors (null otherwise).
  const CapsuleSensors* sensors() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
  TickState last_;
  ClosedLoopSamples samples_;
  double failing_since_ = -1;
  std::string stop_;
};

struct ClosedLoopResult {
  RunSummary run;
  ClosedLoopSamples samples;
};

// Runs the scene's closed loop (scene.trajectory set) with noise seeded by scene.run.seed; writes
// out_dir/log.csv and summary.json (with the metrics) unless out_dir is empty. progress, if set,
// gets the fraction of the simulated duration done, every 1% of it. on_step, if set, sees the world
// after every physics step (videos, extra probes); it must not change the world. Throws SceneError
// on a scene without a trajectory or one the controller rejects. endpoint: the controller side
// (nullptr: in process, scene/scene_control_node.h).
ClosedLoopResult RunClosedLoop(const Scene& scene, const ArmModel& arm, const std::string& out_dir,
                               const std::function<void(double)>& progress = {},
                               const std::function<void(const World&)>& on_step = {},
                               ControllerEndpoint* endpoint = nullptr);

}  // namespace capsim::sim
