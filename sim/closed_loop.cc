// The closed loop in the simulator (see closed_loop.h).
#include "sim/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <utility>

#include "controller/control_node.h"
#include "sim/capsule_sensors.h"
#include "scene/scene_error.h"
#include "scene/scene_control_node.h"
#include "scene/scene_trajectory.h"

namespace capsim::sim {

// SummaryKeys(): scene/summary_keys.cc (Bullet-free, for scene loading in the hardware build).

ClosedLoopSamples PoolSamples(const std::vector<ClosedLoopSamples>& trials) {
  ClosedLoopSamples pooled;
  for (const ClosedLoopSamples& t : trials) {
    pooled.lateral_m.insert(pooled.lateral_m.end(), t.lateral_m.begin(), t.lateral_m.end());
    pooled.heading_rad.insert(pooled.heading_rad.end(), t.heading_rad.begin(), t.heading_rad.end());
    pooled.estimate_position_m.insert(pooled.estimate_position_m.end(),
                                      t.estimate_position_m.begin(), t.estimate_position_m.end());
    pooled.estimate_heading_rad.insert(pooled.estimate_heading_rad.end(),
                                       t.estimate_heading_rad.begin(), t.estimate_heading_rad.end());
    pooled.estimate_rejected_ticks += t.estimate_rejected_ticks;
    pooled.max_magnetic_force = std::max(pooled.max_magnetic_force, t.max_magnetic_force);
    pooled.max_barrier_force = std::max(pooled.max_barrier_force, t.max_barrier_force);
    pooled.arm_contact_steps += t.arm_contact_steps;
    pooled.arm_contact_max_depth = std::max(pooled.arm_contact_max_depth, t.arm_contact_max_depth);
    pooled.path_end_distance = std::max(pooled.path_end_distance, t.path_end_distance);
    pooled.simulated_time += t.simulated_time;
    pooled.wall_time += t.wall_time;
  }
  return pooled;
}

namespace {

void MeanStdMax(const std::vector<double>& x, double scale, nlohmann::json* j,
                const std::string& prefix, const std::string& unit) {
  if (x.empty()) return;  // absent keys fail any expect bound on them
  double sum = 0, max = 0;
  for (double v : x) sum += v, max = std::max(max, v);
  const double mean = sum / x.size();
  double var = 0;
  for (double v : x) var += (v - mean) * (v - mean);
  (*j)[prefix + "_mean_" + unit] = scale * mean;
  (*j)[prefix + "_std_" + unit] = scale * std::sqrt(var / x.size());  // population std
  (*j)[prefix + "_max_" + unit] = scale * max;
}

// ControlStatus as the log's integer code (the enum's order, documented in closed_loop.h).
double StatusCode(controller::ControlStatus s) { return static_cast<double>(static_cast<int>(s)); }

bool IsFailing(controller::ControlStatus s) {
  using controller::ControlStatus;
  return s == ControlStatus::kJointLimit || s == ControlStatus::kWeakCoupling ||
         s == ControlStatus::kInvalidInput || s == ControlStatus::kInvalidConfig;
}

class InProcessEndpoint : public ControllerEndpoint {
 public:
  explicit InProcessEndpoint(std::unique_ptr<controller::ControlNode> node) : node_(std::move(node)) {}
  const controller::ControlOutput& Tick(const controller::CapsuleMessage& message,
                                        const Eigen::VectorXd& q_meas) override {
    return node_->Step(message, q_meas);
  }
  const controller::CapsuleEstimate* estimate() const override { return node_->estimate(); }

 private:
  std::unique_ptr<controller::ControlNode> node_;
};

}  // namespace

nlohmann::json MetricsJson(const ClosedLoopSamples& s) {
  nlohmann::json j;
  MeanStdMax(s.lateral_m, 1e3, &j, "lateral_deviation", "mm");
  MeanStdMax(s.heading_rad, 1.0, &j, "heading_error", "rad");
  MeanStdMax(s.estimate_position_m, 1e3, &j, "estimate_position_error", "mm");
  MeanStdMax(s.estimate_heading_rad, 1.0, &j, "estimate_heading_error", "rad");
  j["estimate_rejected_ticks"] = s.estimate_rejected_ticks;
  j["metric_samples"] = s.lateral_m.size();
  j["max_magnetic_force_N"] = s.max_magnetic_force;
  j["max_barrier_contact_force_N"] = s.max_barrier_force;
  j["arm_contact_steps"] = s.arm_contact_steps;
  j["arm_contact_max_depth_mm"] = 1e3 * s.arm_contact_max_depth;
  j["path_end_distance_mm"] = 1e3 * s.path_end_distance;
  j["simulated_time_s"] = s.simulated_time;
  j["wall_time_s"] = s.wall_time;
  j["real_time_factor"] = s.wall_time > 0 ? s.simulated_time / s.wall_time : 0.0;
  return j;
}

std::vector<std::string> CheckExpect(const Scene& scene, const nlohmann::json& summary) {
  std::vector<std::string> failed;
  for (const ExpectBound& b : scene.expect) {
    char buf[256];
    if (!summary.contains(b.key) || !summary[b.key].is_number()) {
      failed.push_back("expect." + b.key + ": not in the summary (no samples?) (" + b.where + ")");
      continue;
    }
    const double v = summary[b.key].get<double>();
    if (b.has_max && !(v <= b.max)) {
      std::snprintf(buf, sizeof buf, ": %.6g > max %.6g", v, b.max);
      failed.push_back("expect." + b.key + buf + " (" + b.where + ")");
    }
    if (b.has_min && !(v >= b.min)) {
      std::snprintf(buf, sizeof buf, ": %.6g < min %.6g", v, b.min);
      failed.push_back("expect." + b.key + buf + " (" + b.where + ")");
    }
  }
  return failed;
}

struct ClosedLoopController::State {
  const Scene& scene;
  std::unique_ptr<controller::Trajectory> trajectory;  // the simulator's own copy of the path
  std::unique_ptr<InProcessEndpoint> in_process;
  ControllerEndpoint* endpoint = nullptr;
  GaussianNoise noise;
  double sigma = 0;
  bool sensors_mode = false;
  std::unique_ptr<CapsuleSensors> sensors;
  double t_metric0 = 0, t_metric1 = 0;
  Eigen::Vector3d path_end;
  explicit State(const Scene& s) : scene(s), noise(s.run.seed) {}
};

ClosedLoopController::ClosedLoopController(const Scene& scene, const ArmModel& arm, ControllerEndpoint* endpoint)
    : state_(std::make_unique<State>(scene)) {
  State& st = *state_;
  std::string why;
  st.trajectory = MakeSceneTrajectory(scene.trajectory, &why);
  if (!st.trajectory) throw SceneError(scene.file + ": " + why);
  st.endpoint = endpoint;
  if (!st.endpoint) {
    st.in_process = std::make_unique<InProcessEndpoint>(MakeSceneControlNode(scene, arm.chain));
    st.endpoint = st.in_process.get();
  }
  st.sigma = scene.localization.noise;
  st.sensors_mode = scene.localization.mode == "sensors";
  if (st.sensors_mode) st.sensors = std::make_unique<CapsuleSensors>(scene, scene.run.seed);
  st.t_metric0 = scene.trajectory.start_time + scene.trajectory.transient;
  st.t_metric1 = st.trajectory->end_time();
  st.path_end = st.trajectory->Sample(st.trajectory->end_time()).p_des;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  last_.p_true = last_.h_true = last_.p_meas = last_.h_meas = Eigen::Vector3d::Constant(nan);
  last_.est_p_error = last_.est_h_error = last_.lateral = last_.heading = nan;
}

ClosedLoopController::~ClosedLoopController() = default;

double ClosedLoopController::control_period() const { return 1.0 / state_->scene.control.params.rate; }
const CapsuleSensors* ClosedLoopController::sensors() const { return state_->sensors.get(); }

Eigen::VectorXd ClosedLoopController::Tick(const World& world) {
  State& st = *state_;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double t = world.time();
  TickState& k = last_;
  k.p_true = world.p_WCm();
  k.h_true = world.X_WC().linear().col(2);
  k.desired = st.trajectory->Sample(t);
  controller::CapsuleMessage m;
  const Eigen::VectorXd q = world.q();
  bool has_estimate = true;
  if (st.sensors_mode) {
    st.sensors->Update(world);
    m.kind = controller::CapsuleMessage::Kind::kSensors;
    m.sensors = st.sensors->Frame(t);
    k.out = &st.endpoint->Tick(m, q);
    const controller::CapsuleEstimate* e = st.endpoint->estimate();
    has_estimate = e && e->status == controller::EstimatorStatus::kOk;
    k.est_status = e ? static_cast<double>(static_cast<int>(e->status)) : nan;
    k.p_meas = has_estimate ? e->pose.p_c : Eigen::Vector3d::Constant(nan);
    k.h_meas = has_estimate ? e->pose.h_c : Eigen::Vector3d::Constant(nan);
  } else {
    for (int i = 0; i < 3; ++i) k.p_meas[i] = k.p_true[i] + st.sigma * st.noise.Next();
    k.h_meas = k.h_true;
    m.kind = controller::CapsuleMessage::Kind::kPose;
    m.pose.time = t;
    m.pose.p_c = k.p_meas;
    m.pose.h_c = k.h_true;
    k.out = &st.endpoint->Tick(m, q);
  }
  k.est_p_error = has_estimate ? (k.p_meas - k.p_true).norm() : nan;
  k.est_h_error = has_estimate ? std::atan2(k.h_meas.cross(k.h_true).norm(), k.h_meas.dot(k.h_true)) : nan;
  // the paper's metrics: true pose against the path, heading in the barrier plane
  k.lateral = st.trajectory->LateralDeviation(k.p_true);
  const Eigen::Vector3d h_plane(k.h_true.x(), k.h_true.y(), 0);
  k.heading = h_plane.norm() > 0 ? st.trajectory->HeadingError(k.p_true, h_plane) : M_PI / 2;
  if (t >= st.t_metric0 && t <= st.t_metric1) {
    samples_.lateral_m.push_back(std::abs(k.lateral));
    samples_.heading_rad.push_back(k.heading);
    if (has_estimate) {
      samples_.estimate_position_m.push_back(k.est_p_error);
      samples_.estimate_heading_rad.push_back(k.est_h_error);
    } else {
      ++samples_.estimate_rejected_ticks;
    }
  }
  if (IsFailing(k.out->status)) {
    if (failing_since_ < 0) failing_since_ = t;
    if (t - failing_since_ >= st.scene.control.failure_time && stop_.empty()) {
      char buf[64];
      std::snprintf(buf, sizeof buf, " for %.3g s from t = %.3f s: ", t - failing_since_, failing_since_);
      stop_ = std::string("control: ") + controller::ControlStatusName(k.out->status) + buf + k.out->message;
    }
  } else {
    failing_since_ = -1;
  }
  return k.out->q_cmd.size() == q.size() ? k.out->q_cmd : q;
}

const std::string& ClosedLoopController::AfterStep(const World& world) {
  if (state_->sensors) state_->sensors->Update(world);
  samples_.max_magnetic_force = std::max(samples_.max_magnetic_force, world.magnetic_wrench().force.norm());
  samples_.max_barrier_force = std::max(samples_.max_barrier_force, world.BarrierContactForce().norm());
  samples_.arm_contact_steps = world.arm_contacts().steps;
  samples_.arm_contact_max_depth = world.arm_contacts().max_depth;
  samples_.path_end_distance = (world.p_WCm() - state_->path_end).norm();
  return stop_;
}

const std::vector<std::string>& ClosedLoopController::Columns() {
  static const std::vector<std::string> columns = {
      "true_x [m]", "true_y [m]", "true_z [m]", "true_hx [1]", "true_hy [1]", "true_hz [1]",
      "est_x [m]", "est_y [m]", "est_z [m]", "filt_x [m]", "filt_y [m]", "filt_z [m]",
      "des_x [m]", "des_y [m]", "des_z [m]", "des_hx [1]", "des_hy [1]", "des_hz [1]",
      "lateral_deviation [m]", "heading_error [rad]", "pred_fx [N]", "pred_fy [N]", "pred_fz [N]",
      "control_status [code]", "est_hx [1]", "est_hy [1]", "est_hz [1]", "estimator_status [code]",
      "est_position_error [m]", "est_heading_error [rad]"};
  return columns;
}

void ClosedLoopController::AppendRow(std::vector<double>* row) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const TickState& k = last_;
  auto put3 = [row](const Eigen::Vector3d& v) { row->insert(row->end(), {v.x(), v.y(), v.z()}); };
  const Eigen::Vector3d none = Eigen::Vector3d::Constant(nan);
  put3(k.p_true), put3(k.h_true), put3(k.p_meas);
  put3(k.out ? k.out->pose.p : none);
  put3(k.out ? k.desired.p_des : none), put3(k.out ? k.desired.h_des : none);
  row->push_back(k.lateral), row->push_back(k.heading);
  put3(k.out ? k.out->wrench.force : none);
  row->push_back(k.out ? StatusCode(k.out->status) : nan);
  put3(k.h_meas);
  row->push_back(k.est_status), row->push_back(k.est_p_error), row->push_back(k.est_h_error);
}

void ClosedLoopController::ExtendSummary(nlohmann::json* j) {
  const Scene& scene = state_->scene;
  samples_.simulated_time = (*j)["simulated_time_s"].get<double>();
  samples_.wall_time = (*j)["wall_time_s"].get<double>();
  const nlohmann::json metrics = MetricsJson(samples_);  // kept alive while iterated
  for (auto it = metrics.begin(); it != metrics.end(); ++it) (*j)[it.key()] = it.value();
  (*j)["seed"] = scene.run.seed;
  (*j)["magnetics_model"] = magnetics::WrenchModelName(scene.magnetics.model);
  (*j)["control_model"] = magnetics::WrenchModelName(scene.control.params.model);
  (*j)["localization_mode"] = scene.localization.mode;
  (*j)["localization_noise_m"] = state_->sigma;
  if (state_->sensors_mode) (*j)["localization_method"] = scene.localization.sensors.method;
  (*j)["control_rate_Hz"] = scene.control.params.rate;
  (*j)["metric_window_s"] = {state_->t_metric0, state_->t_metric1};
}

ClosedLoopResult RunClosedLoop(const Scene& scene, const ArmModel& arm, const std::string& out_dir,
                               const std::function<void(double)>& progress,
                               const std::function<void(const World&)>& on_step,
                               ControllerEndpoint* endpoint) {
  ClosedLoopController loop(scene, arm, endpoint);
  RunOptions options;
  options.control_period = loop.control_period();
  options.out_dir = out_dir;
  options.hook = [&](const World& world) { return loop.Tick(world); };
  const std::int64_t total_steps = std::llround(scene.run.duration / scene.physics.dt);
  const std::int64_t progress_every = std::max<std::int64_t>(1, total_steps / 100);
  options.after_step = [&](const World& world) -> std::string {
    const std::string& stop = loop.AfterStep(world);
    if (on_step) on_step(world);
    if (progress && world.steps() % progress_every == 0) {
      progress(static_cast<double>(world.steps()) / total_steps);
    }
    return stop;
  };
  for (const std::string& c : ClosedLoopController::Columns()) options.extra_columns.push_back(c);
  options.extra_row = [&](std::vector<double>* row) { loop.AppendRow(row); };
  options.extend_summary = [&](nlohmann::json* j) { loop.ExtendSummary(j); };
  ClosedLoopResult result;
  result.run = RunScene(scene, &arm, options);
  result.samples = loop.samples();
  result.samples.simulated_time = result.run.simulated_time;
  result.samples.wall_time = result.run.wall_time;
  return result;
}

}  // namespace capsim::sim
