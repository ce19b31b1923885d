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

ClosedLoopResult RunClosedLoop(const Scene& scene, const ArmModel& arm, const std::string& out_dir,
                               const std::function<void(double)>& progress,
                               const std::function<void(const World&)>& on_step,
                               ControllerEndpoint* endpoint) {
  std::string why;
  // the simulator's own copy of the path, for the metrics and the log
  const std::unique_ptr<controller::Trajectory> trajectory =
      MakeSceneTrajectory(scene.trajectory, &why);
  if (!trajectory) throw SceneError(scene.file + ": " + why);
  std::unique_ptr<InProcessEndpoint> in_process;
  if (!endpoint) {
    in_process = std::make_unique<InProcessEndpoint>(MakeSceneControlNode(scene, arm.chain));
    endpoint = in_process.get();
  }

  GaussianNoise noise(scene.run.seed);
  const double sigma = scene.localization.noise;
  const bool sensors_mode = scene.localization.mode == "sensors";
  std::unique_ptr<CapsuleSensors> sensors;
  if (sensors_mode) sensors = std::make_unique<CapsuleSensors>(scene, scene.run.seed);
  const double t_metric0 = scene.trajectory.start_time + scene.trajectory.transient;
  const double t_metric1 = trajectory->end_time();
  const double failure_time = scene.control.failure_time;
  const double nan = std::numeric_limits<double>::quiet_NaN();

  // state shared by the hook, the step observer and the log writer (all on this thread)
  ClosedLoopResult result;
  const controller::ControlOutput* out = nullptr;
  Eigen::Vector3d p_true = Eigen::Vector3d::Constant(nan), h_true = p_true, p_meas = p_true;
  Eigen::Vector3d h_meas = p_true;
  double est_status = -1, est_p_error = nan, est_h_error = nan;
  controller::TrajectorySample desired;
  double lateral = nan, heading = nan, failing_since = -1;
  std::string stop;

  RunOptions options;
  options.control_period = 1.0 / scene.control.params.rate;
  options.out_dir = out_dir;
  options.hook = [&](const World& world) -> Eigen::VectorXd {
    const double t = world.time();
    p_true = world.p_WCm();
    h_true = world.X_WC().linear().col(2);
    desired = trajectory->Sample(t);
    controller::CapsuleMessage m;
    const Eigen::VectorXd q = world.q();
    bool has_estimate = true;
    if (sensors_mode) {
      sensors->Update(world);
      m.kind = controller::CapsuleMessage::Kind::kSensors;
      m.sensors = sensors->Frame(t);
      out = &endpoint->Tick(m, q);
      const controller::CapsuleEstimate* e = endpoint->estimate();
      has_estimate = e && e->status == controller::EstimatorStatus::kOk;
      est_status = e ? static_cast<double>(static_cast<int>(e->status)) : nan;
      p_meas = has_estimate ? e->pose.p_c : Eigen::Vector3d::Constant(nan);
      h_meas = has_estimate ? e->pose.h_c : Eigen::Vector3d::Constant(nan);
    } else {
      for (int i = 0; i < 3; ++i) p_meas[i] = p_true[i] + sigma * noise.Next();
      h_meas = h_true;
      m.kind = controller::CapsuleMessage::Kind::kPose;
      m.pose.time = t;
      m.pose.p_c = p_meas;
      m.pose.h_c = h_true;
      out = &endpoint->Tick(m, q);
    }
    est_p_error = has_estimate ? (p_meas - p_true).norm() : nan;
    est_h_error = has_estimate ? std::atan2(h_meas.cross(h_true).norm(), h_meas.dot(h_true)) : nan;
    // the paper's metrics: true pose against the path, heading in the barrier plane
    lateral = trajectory->LateralDeviation(p_true);
    const Eigen::Vector3d h_plane(h_true.x(), h_true.y(), 0);
    heading = h_plane.norm() > 0 ? trajectory->HeadingError(p_true, h_plane) : M_PI / 2;
    if (t >= t_metric0 && t <= t_metric1) {
      result.samples.lateral_m.push_back(std::abs(lateral));
      result.samples.heading_rad.push_back(heading);
      if (has_estimate) {
        result.samples.estimate_position_m.push_back(est_p_error);
        result.samples.estimate_heading_rad.push_back(est_h_error);
      } else {
        ++result.samples.estimate_rejected_ticks;
      }
    }
    if (IsFailing(out->status)) {
      if (failing_since < 0) failing_since = t;
      if (t - failing_since >= failure_time && stop.empty()) {
        char buf[64];
        std::snprintf(buf, sizeof buf, " for %.3g s from t = %.3f s: ", t - failing_since,
                      failing_since);
        stop = std::string("control: ") + controller::ControlStatusName(out->status) + buf +
               out->message;
      }
    } else {
      failing_since = -1;
    }
    return out->q_cmd.size() == q.size() ? out->q_cmd : q;
  };
  const Eigen::Vector3d path_end = trajectory->Sample(trajectory->end_time()).p_des;
  const std::int64_t total_steps = std::llround(scene.run.duration / scene.physics.dt);
  const std::int64_t progress_every = std::max<std::int64_t>(1, total_steps / 100);
  options.after_step = [&](const World& world) -> std::string {
    if (sensors) sensors->Update(world);
    result.samples.max_magnetic_force =
        std::max(result.samples.max_magnetic_force, world.magnetic_wrench().force.norm());
    result.samples.max_barrier_force =
        std::max(result.samples.max_barrier_force, world.BarrierContactForce().norm());
    result.samples.arm_contact_steps = world.arm_contacts().steps;
    result.samples.arm_contact_max_depth = world.arm_contacts().max_depth;
    result.samples.path_end_distance = (world.p_WCm() - path_end).norm();
    if (on_step) on_step(world);
    if (progress && world.steps() % progress_every == 0) {
      progress(static_cast<double>(world.steps()) / total_steps);
    }
    return stop;
  };
  for (const char* c : {"true_x [m]", "true_y [m]", "true_z [m]", "true_hx [1]", "true_hy [1]",
                        "true_hz [1]", "est_x [m]", "est_y [m]", "est_z [m]", "filt_x [m]",
                        "filt_y [m]", "filt_z [m]", "des_x [m]", "des_y [m]", "des_z [m]",
                        "des_hx [1]", "des_hy [1]", "des_hz [1]", "lateral_deviation [m]",
                        "heading_error [rad]", "pred_fx [N]", "pred_fy [N]", "pred_fz [N]",
                        "control_status [code]", "est_hx [1]", "est_hy [1]", "est_hz [1]",
                        "estimator_status [code]", "est_position_error [m]",
                        "est_heading_error [rad]"}) {
    options.extra_columns.push_back(c);
  }
  options.extra_row = [&](std::vector<double>* row) {
    auto put3 = [row](const Eigen::Vector3d& v) { row->insert(row->end(), {v.x(), v.y(), v.z()}); };
    const Eigen::Vector3d none = Eigen::Vector3d::Constant(nan);
    put3(p_true), put3(h_true), put3(p_meas);
    put3(out ? out->pose.p : none);
    put3(out ? desired.p_des : none), put3(out ? desired.h_des : none);
    row->push_back(lateral), row->push_back(heading);
    put3(out ? out->wrench.force : none);
    row->push_back(out ? StatusCode(out->status) : nan);
    put3(h_meas);
    row->push_back(est_status), row->push_back(est_p_error), row->push_back(est_h_error);
  };
  options.extend_summary = [&](nlohmann::json* j) {
    result.samples.simulated_time = (*j)["simulated_time_s"].get<double>();
    result.samples.wall_time = (*j)["wall_time_s"].get<double>();
    const nlohmann::json metrics = MetricsJson(result.samples);  // kept alive while iterated
    for (auto it = metrics.begin(); it != metrics.end(); ++it) (*j)[it.key()] = it.value();
    (*j)["seed"] = scene.run.seed;
    (*j)["magnetics_model"] = magnetics::WrenchModelName(scene.magnetics.model);
    (*j)["control_model"] = magnetics::WrenchModelName(scene.control.params.model);
    (*j)["localization_mode"] = scene.localization.mode;
    (*j)["localization_noise_m"] = sigma;
    if (sensors_mode) (*j)["localization_method"] = scene.localization.sensors.method;
    (*j)["control_rate_Hz"] = scene.control.params.rate;
    (*j)["metric_window_s"] = {t_metric0, t_metric1};
  };
  result.run = RunScene(scene, &arm, options);
  result.samples.simulated_time = result.run.simulated_time;
  result.samples.wall_time = result.run.wall_time;
  return result;
}

}  // namespace capsim::sim
