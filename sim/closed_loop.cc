// The closed loop in the simulator (see closed_loop.h).
#include "sim/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "controller/control_loop.h"
#include "sim/scene_error.h"
#include "sim/scene_trajectory.h"

namespace capsim::sim {

double GaussianNoise::Uniform() {
  // top 53 bits -> (0, 1]: never 0, so log() below is finite
  return (static_cast<double>(engine_() >> 11) + 1.0) * 0x1.0p-53;
}

double GaussianNoise::Next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double r = std::sqrt(-2.0 * std::log(Uniform()));
  const double phi = 2.0 * M_PI * Uniform();
  spare_ = r * std::sin(phi);
  has_spare_ = true;
  return r * std::cos(phi);
}

// SummaryKeys(): sim/summary_keys.cc (Bullet-free, for scene loading in the hardware build).

ClosedLoopSamples PoolSamples(const std::vector<ClosedLoopSamples>& trials) {
  ClosedLoopSamples pooled;
  for (const ClosedLoopSamples& t : trials) {
    pooled.lateral_m.insert(pooled.lateral_m.end(), t.lateral_m.begin(), t.lateral_m.end());
    pooled.heading_rad.insert(pooled.heading_rad.end(), t.heading_rad.begin(), t.heading_rad.end());
    pooled.max_magnetic_force = std::max(pooled.max_magnetic_force, t.max_magnetic_force);
    pooled.max_barrier_force = std::max(pooled.max_barrier_force, t.max_barrier_force);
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

}  // namespace

nlohmann::json MetricsJson(const ClosedLoopSamples& s) {
  nlohmann::json j;
  MeanStdMax(s.lateral_m, 1e3, &j, "lateral_deviation", "mm");
  MeanStdMax(s.heading_rad, 1.0, &j, "heading_error", "rad");
  j["metric_samples"] = s.lateral_m.size();
  j["max_magnetic_force_N"] = s.max_magnetic_force;
  j["max_barrier_contact_force_N"] = s.max_barrier_force;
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
                               const std::function<void(double)>& progress) {
  std::string why;
  const std::unique_ptr<controller::Trajectory> trajectory =
      MakeSceneTrajectory(scene.trajectory, &why);
  if (!trajectory) throw SceneError(scene.file + ": " + why);
  magnetics::MagnetPair magnets;
  magnets.epm = scene.epm;
  magnets.capsule = scene.capsule.magnet;
  magnets.exact_axial_nodes = scene.magnetics.exact_axial_nodes;
  magnets.exact_azimuthal_nodes = scene.magnetics.exact_azimuthal_nodes;
  controller::ControlLoop loop(scene.control.params, arm.chain, magnets);
  if (!loop.ok()) throw SceneError(scene.file + ": " + loop.error());

  GaussianNoise noise(scene.run.seed);
  const double sigma = scene.localization.noise;
  const double t_metric0 = scene.trajectory.start_time + scene.trajectory.transient;
  const double t_metric1 = trajectory->end_time();
  const double failure_time = scene.control.failure_time;
  const double nan = std::numeric_limits<double>::quiet_NaN();

  // state shared by the hook, the step observer and the log writer (all on this thread)
  ClosedLoopResult result;
  const controller::ControlOutput* out = nullptr;
  Eigen::Vector3d p_true = Eigen::Vector3d::Constant(nan), h_true = p_true, p_meas = p_true;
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
    for (int i = 0; i < 3; ++i) p_meas[i] = p_true[i] + sigma * noise.Next();
    desired = trajectory->Sample(t);
    controller::PoseMeasurement m;
    m.time = t;
    m.p_c = p_meas;
    m.h_c = h_true;
    const Eigen::VectorXd q = world.q();
    out = &loop.Step(m, q, desired);
    // the paper's metrics: true pose against the path, heading in the barrier plane
    lateral = trajectory->LateralDeviation(p_true);
    const Eigen::Vector3d h_plane(h_true.x(), h_true.y(), 0);
    heading = h_plane.norm() > 0 ? trajectory->HeadingError(p_true, h_plane) : M_PI / 2;
    if (t >= t_metric0 && t <= t_metric1) {
      result.samples.lateral_m.push_back(std::abs(lateral));
      result.samples.heading_rad.push_back(heading);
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
  const std::int64_t total_steps = std::llround(scene.run.duration / scene.physics.dt);
  const std::int64_t progress_every = std::max<std::int64_t>(1, total_steps / 100);
  options.after_step = [&](const World& world) -> std::string {
    result.samples.max_magnetic_force =
        std::max(result.samples.max_magnetic_force, world.magnetic_wrench().force.norm());
    result.samples.max_barrier_force =
        std::max(result.samples.max_barrier_force, world.BarrierContactForce().norm());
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
                        "control_status [code]"}) {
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
  };
  options.extend_summary = [&](nlohmann::json* j) {
    result.samples.simulated_time = (*j)["simulated_time_s"].get<double>();
    result.samples.wall_time = (*j)["wall_time_s"].get<double>();
    const nlohmann::json metrics = MetricsJson(result.samples);  // kept alive while iterated
    for (auto it = metrics.begin(); it != metrics.end(); ++it) (*j)[it.key()] = it.value();
    (*j)["seed"] = scene.run.seed;
    (*j)["magnetics_model"] = magnetics::WrenchModelName(scene.magnetics.model);
    (*j)["control_model"] = magnetics::WrenchModelName(scene.control.params.model);
    (*j)["localization_noise_m"] = sigma;
    (*j)["control_rate_Hz"] = scene.control.params.rate;
  };
  result.run = RunScene(scene, &arm, options);
  result.samples.simulated_time = result.run.simulated_time;
  result.samples.wall_time = result.run.wall_time;
  return result;
}

}  // namespace capsim::sim
