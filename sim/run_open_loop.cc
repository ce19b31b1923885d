// Run loop with a per-control-tick hook, CSV log and JSON summary (see run_open_loop.h).
#include "sim/run_open_loop.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "controller/inverse_kinematics.h"
#include "common/input_error.h"
#include "scene/scene_error.h"

namespace capsim::sim {

ScriptHook::ScriptHook(const Scene& scene, const controller::KinematicChain& chain) {
  const Eigen::VectorXd q0 = scene.arm.q0.size() == chain.dof() ? scene.arm.q0 : Eigen::VectorXd::Zero(chain.dof());
  if (scene.script.kind == ScriptSpec::Kind::kNone || scene.script.waypoints.empty()) {
    times_ = {0.0};
    q_ = {q0};
    return;
  }
  const Eigen::Matrix3d R_WE0 = controller::CalcEpmPose(chain, q0).linear();
  Eigen::VectorXd seed = q0;
  for (size_t i = 0; i < scene.script.waypoints.size(); ++i) {
    const ScriptWaypoint& w = scene.script.waypoints[i];
    times_.push_back(w.t);
    if (scene.script.kind == ScriptSpec::Kind::kJoints) {
      q_.push_back(w.q);
      continue;
    }
    controller::EpmTarget target;
    target.p_WEo = w.epm_position;
    target.full_pose = true;
    target.R_WE = R_WE0;
    const controller::IkResult ik = controller::SolveEpmIk(chain, target, seed);
    if (ik.status != controller::IkStatus::kConverged) {
      throw SceneError(scene.file + ": script.waypoints[" + std::to_string(i) +
                       "].epm_position: unreachable with the initial EPM orientation (" + ik.message + ")");
    }
    q_.push_back(ik.q);
    seed = ik.q;
  }
}

Eigen::VectorXd ScriptHook::operator()(double t) const {
  if (t <= times_.front()) return q_.front();
  for (size_t i = 1; i < times_.size(); ++i) {
    if (t <= times_[i]) {
      const double s = (t - times_[i - 1]) / (times_[i] - times_[i - 1]);
      return q_[i - 1] + s * (q_[i] - q_[i - 1]);
    }
  }
  return q_.back();
}

namespace {

void WriteHeader(std::ostream& out, int dof, const std::vector<std::string>& extra) {
  std::vector<std::string> cols = {"t [s]"};
  for (int i = 0; i < dof; ++i) cols.push_back("q" + std::to_string(i + 1) + " [rad]");
  for (const char* c : {"epm_x [m]", "epm_y [m]", "epm_z [m]", "epm_qw [1]", "epm_qx [1]", "epm_qy [1]",
                        "epm_qz [1]", "capsule_x [m]", "capsule_y [m]", "capsule_z [m]",
                        "capsule_qw [1]", "capsule_qx [1]", "capsule_qy [1]", "capsule_qz [1]",
                        "capsule_vx [m/s]", "capsule_vy [m/s]", "capsule_vz [m/s]",
                        "capsule_wx [rad/s]", "capsule_wy [rad/s]", "capsule_wz [rad/s]",
                        "mag_fx [N]", "mag_fy [N]", "mag_fz [N]", "mag_tx [N m]", "mag_ty [N m]",
                        "mag_tz [N m]", "barrier_fx [N]", "barrier_fy [N]", "barrier_fz [N]",
                        "tether_kinetic [J]", "tether_gravity [J]", "tether_elastic [J]",
                        "tether_energy [J]"})
    cols.push_back(c);
  cols.insert(cols.end(), extra.begin(), extra.end());
  for (size_t i = 0; i < cols.size(); ++i) out << (i ? "," : "") << cols[i];
  out << "\n";
}

void WriteRow(std::ostream& out, const World& w, const RunOptions& options) {
  out << w.time();
  auto put = [&out](double x) { out << "," << x; };
  const Eigen::VectorXd q = w.q();
  for (int i = 0; i < q.size(); ++i) put(q[i]);
  const Eigen::Isometry3d X_WE = w.X_WE(), X_WC = w.X_WC();
  const Eigen::Quaterniond qe(X_WE.linear()), qc(X_WC.linear());
  for (int i = 0; i < 3; ++i) put(X_WE.translation()[i]);
  put(qe.w()), put(qe.x()), put(qe.y()), put(qe.z());
  for (int i = 0; i < 3; ++i) put(X_WC.translation()[i]);
  put(qc.w()), put(qc.x()), put(qc.y()), put(qc.z());
  const Eigen::Vector3d v = w.v_WC(), om = w.w_WC(), bf = w.BarrierContactForce();
  for (int i = 0; i < 3; ++i) put(v[i]);
  for (int i = 0; i < 3; ++i) put(om[i]);
  for (int i = 0; i < 3; ++i) put(w.magnetic_wrench().force[i]);
  for (int i = 0; i < 3; ++i) put(w.magnetic_wrench().torque[i]);
  for (int i = 0; i < 3; ++i) put(bf[i]);
  const TetherEnergy e = w.Energy();
  put(e.kinetic), put(e.gravity), put(e.elastic), put(e.total());
  if (options.extra_row) {
    std::vector<double> extra;
    options.extra_row(&extra);
    for (double x : extra) put(x);
  }
  out << "\n";
}

std::string HashHex(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace

RunSummary RunScene(const Scene& scene, const ArmModel* arm, const RunOptions& options) {
  World world(scene, arm, options.world);
  ControlHook hook = options.hook;
  std::unique_ptr<ScriptHook> script;
  if (!hook && arm) {
    script = std::make_unique<ScriptHook>(scene, arm->chain);
    const double dt = scene.physics.dt;
    hook = [s = script.get(), dt](const World& w) { return (*s)(w.time() + dt); };
  }
  std::ofstream log;
  std::filesystem::path dir(options.out_dir);
  if (!options.out_dir.empty()) {
    std::filesystem::create_directories(dir);
    log.open(dir / "log.csv.tmp");
    if (!log) throw InputError((dir / "log.csv.tmp").string() + ": cannot write");
    log << std::setprecision(10);
    WriteHeader(log, arm ? arm->chain.dof() : 0, options.extra_columns);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::int64_t total_steps = std::llround(scene.run.duration / scene.physics.dt);
  const std::int64_t log_every =
      std::max<std::int64_t>(1, std::llround(1.0 / (scene.run.log_rate * scene.physics.dt)));
  const std::int64_t control_every =
      options.control_period > 0 ? std::max<std::int64_t>(1, std::llround(options.control_period / scene.physics.dt)) : 1;
  RunSummary summary;
  summary.status = "ok";
  // a write that fails (a full disk, a file-size limit) stops the run at once, naming the file
  const auto write_row = [&] {
    WriteRow(log, world, options);
    if (!log) throw InputError((dir / "log.csv.tmp").string() + ": cannot write (is the disk full?)");
  };
  if (log.is_open()) write_row();
  for (std::int64_t i = 0; i < total_steps; ++i) {
    if (hook && i % control_every == 0) world.SetJointTargets(hook(world));
    const StepResult r = world.Step();
    if (!r.ok()) {
      summary.ok = false;
      summary.status = std::string(StepStatusName(r.status)) + ": " + r.message;
      break;
    }
    if (options.after_step) {
      const std::string stop = options.after_step(world);
      if (!stop.empty()) {
        summary.ok = false;
        summary.status = stop;
        if (log.is_open()) write_row();  // the state it stopped in
        break;
      }
    }
    if (log.is_open() && world.steps() % log_every == 0) write_row();
  }
  summary.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  summary.simulated_time = world.time();
  summary.steps = world.steps();
  summary.real_time_factor = summary.wall_time > 0 ? summary.simulated_time / summary.wall_time : 0;
  summary.state_hash = world.StateHash();
  if (log.is_open()) {
    log.close();
    if (!log) throw InputError((dir / "log.csv.tmp").string() + ": cannot write (is the disk full?)");
    nlohmann::json j;
    j["scene"] = scene.file;
    j["simulated_time_s"] = summary.simulated_time;
    j["wall_time_s"] = summary.wall_time;
    j["real_time_factor"] = summary.real_time_factor;
    j["steps"] = summary.steps;
    j["dt_s"] = scene.physics.dt;
    j["status"] = summary.status;
    j["ok"] = summary.ok;
    j["state_hash"] = HashHex(summary.state_hash);
    if (world.has_arm()) {
      const ArmContactReport& arm = world.arm_contacts();
      j["arm_contact_steps"] = arm.steps;
      j["arm_contact_max_depth_mm"] = 1e3 * arm.max_depth;
      if (!arm.first.empty()) j["arm_contact_first"] = arm.first;
    }
    if (options.extend_summary) options.extend_summary(&j);
    std::ofstream js(dir / "summary.json.tmp");
    js << j.dump(2) << "\n";
    js.close();
    if (!js) throw InputError((dir / "summary.json.tmp").string() + ": cannot write (is the disk full?)");
    std::filesystem::rename(dir / "log.csv.tmp", dir / "log.csv");
    std::filesystem::rename(dir / "summary.json.tmp", dir / "summary.json");
  }
  return summary;
}

}  // namespace capsim::sim
