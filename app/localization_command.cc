// `capsim localize-table SCENE [--set k=v]... [--method M] [--distances D,...] [--seconds S]`:
// the sensors mode's accuracy against the EPM-capsule distance, without physics. For each distance
// d the capsule rests on the scene's start pose (heading along the EPM's mid-plane field) with the
// EPM centre d above it, magnetized along -heading (the line/sine geometry), and at three EPM
// offsets of a few mm (typical tracking errors: (0, 0), (5, 5) and (-5, 3) mm along and across the
// path). The scene's sensor models (sim/hall_sensor.h, sim/imu_sensor.h: noise, bias,
// quantization, range) feed the scene's estimator (controller/capsule_estimator.h) for S seconds
// at the Hall rate; the first second is left out (filter start). Prints a markdown table: position
// and heading error (mean, std, max) over the ok samples, the fraction of rejected samples and the
// mean time per estimator step. Deterministic for the scene's run.seed.
#include <algorithm>
#include <chrono>
#include <iterator>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "controller/capsule_estimator.h"
#include "app/command_registry.h"
#include "app/scene_options.h"
#include "sim/gaussian_noise.h"
#include "sim/hall_sensor.h"
#include "sim/imu_sensor.h"
#include "scene/scene_control_node.h"

namespace capsim::app {
namespace {

struct Stats {
  std::vector<double> v;
  double Mean() const {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? NAN : s / v.size();
  }
  double Std() const {
    const double m = Mean();
    double s = 0;
    for (double x : v) s += (x - m) * (x - m);
    return v.empty() ? NAN : std::sqrt(s / v.size());
  }
  double Max() const {
    double m = v.empty() ? NAN : 0;
    for (double x : v) m = std::max(m, x);
    return m;
  }
};

std::vector<double> ParseDistances(const std::string& text) {
  std::vector<double> d;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string part = text.substr(start, comma == std::string::npos ? std::string::npos
                                                                            : comma - start);
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != '\0' || !std::isfinite(v) || v < 0.06 || v > 1.0)
      throw UsageError("--distances: expected comma-separated distances in [0.06, 1] m, got \"" +
                       text + "\"");
    d.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return d;
}

void RunTable(const sim::Scene& scene, const std::vector<double>& distances, double seconds) {
  const sim::SensorsSpec& spec = scene.localization.sensors;
  controller::CapsuleEstimatorParams params = sim::MakeSceneEstimatorParams(scene);
  controller::CapsuleEstimator estimator(params);
  if (!estimator.ok()) throw UsageError(scene.file + ": " + estimator.error());
  const double dt = 1.0 / spec.hall.rate;
  const int samples = static_cast<int>(std::llround(seconds / dt));
  const int skip = static_cast<int>(std::llround(1.0 / dt));
  const Eigen::Isometry3d X_WC = scene.capsule.initial.ToIsometry();
  const Eigen::Vector3d heading = X_WC.linear().col(2);
  const Eigen::Vector3d lateral = Eigen::Vector3d::UnitZ().cross(heading).normalized();
  const Eigen::Vector3d p_WCm = X_WC * scene.capsule.magnet_offset;
  std::printf("method: %s; Hall noise %.3g T, bias %.3g T, LSB %.3g T, range %.3g T; IMU accel "
              "noise %.3g m/s^2, bias %.3g m/s^2, gyro noise %.3g rad/s, bias %.3g rad/s, walk "
              "%.3g rad/s/sqrt(s); %d samples per pose after 1 s\n\n",
              spec.method.c_str(), spec.hall.noise, spec.hall.bias, spec.hall.resolution,
              spec.hall.range, spec.imu.accel_noise, spec.imu.accel_bias, spec.imu.gyro_noise,
              spec.imu.gyro_bias, spec.imu.gyro_bias_walk, samples - skip);
  std::printf("| distance (mm) | |B| (mT) | position error mean +- std, max (mm) | heading error "
              "mean +- std, max (deg) | rejected | us/step |\n|---|---|---|---|---|---|\n");
  const Eigen::Vector2d offsets[] = {{0, 0}, {0.005, 0.005}, {-0.005, 0.003}};
  std::uint64_t stream = 1000;
  for (double d : distances) {
    Stats pos, head;
    int rejected = 0, total = 0;
    double step_time = 0, field = 0;
    for (const Eigen::Vector2d& o : offsets) {
      Eigen::Isometry3d X_WE = Eigen::Isometry3d::Identity();
      const Eigen::Vector3d ez = -heading;
      const Eigen::Vector3d ex = -Eigen::Vector3d::UnitZ();
      X_WE.linear() << ex, ez.cross(ex), ez;
      X_WE.translation() = p_WCm + Eigen::Vector3d(0, 0, d) + o[0] * heading + o[1] * lateral;
      sim::HallSensor hall[2] = {
          sim::HallSensor(spec.hall.triplet[0], spec.hall, scene.capsule.magnet,
                          scene.capsule.magnet_offset, sim::DeriveSeed(scene.run.seed, ++stream)),
          sim::HallSensor(spec.hall.triplet[1], spec.hall, scene.capsule.magnet,
                          scene.capsule.magnet_offset, sim::DeriveSeed(scene.run.seed, ++stream))};
      sim::ImuSensor imu(spec.imu, scene.physics.gravity,
                         sim::DeriveSeed(scene.run.seed, ++stream));
      estimator.Reset();
      for (int i = 0; i < samples; ++i) {
        controller::SensorFrame f;
        f.time = i * dt;
        for (int k = 0; k < 2; ++k) {
          const sim::HallReading r = hall[k].Sample(scene.epm, X_WE, X_WC);
          f.B_Hk[k] = r.B_H;
          f.hall_saturated[k] = r.saturated;
        }
        const sim::ImuReading r =
            imu.Sample(f.time, X_WC, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
        f.accel_I = r.accel_I;
        f.gyro_I = r.gyro_I;
        const auto t0 = std::chrono::steady_clock::now();
        const controller::CapsuleEstimate& e = estimator.Step(f, X_WE);
        step_time += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (i < skip) continue;
        ++total;
        if (e.status != controller::EstimatorStatus::kOk) {
          ++rejected;
          continue;
        }
        pos.v.push_back((e.pose.p_c - p_WCm).norm());
        head.v.push_back(std::atan2(e.pose.h_c.cross(heading).norm(), e.pose.h_c.dot(heading)));
      }
      const sim::HallReading last = hall[0].Sample(scene.epm, X_WE, X_WC);
      field += (hall[0].R_CH() * last.B_H - hall[0].B_own_C()).norm() / std::size(offsets);
    }
    const double deg = 180 / M_PI;
    std::printf("| %.0f | %.1f | %.3f +- %.3f, %.3f | %.3f +- %.3f, %.3f | %.1f %% | %.1f |\n",
                d * 1e3, field * 1e3, pos.Mean() * 1e3, pos.Std() * 1e3, pos.Max() * 1e3,
                head.Mean() * deg, head.Std() * deg, head.Max() * deg,
                100.0 * rejected / std::max(1, total),
                1e6 * step_time / (samples * std::size(offsets)));
  }
}

CommandRegistration reg([](CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "localize-table",
      "sensors-mode localization error against EPM-capsule distance (no physics)");
  auto* args = new SceneArgs;
  auto* method = new std::string;
  auto* distances = new std::string("0.06,0.07,0.08,0.09,0.1,0.11,0.12,0.14,0.16");
  auto* seconds = new double(4.0);
  AddSceneArgs(cmd, args);
  cmd->add_option("--method", *method, "dipole-inversion or field-map (default: the scene's)");
  cmd->add_option("--distances", *distances, "EPM centre heights above the capsule, m");
  cmd->add_option("--seconds", *seconds, "seconds of samples per pose (>= 2)");
  cmd->callback([=] {
    sim::Scene scene = LoadSceneArgs(*args);
    if (!method->empty()) {
      if (*method != "dipole-inversion" && *method != "field-map")
        throw UsageError("--method: expected dipole-inversion or field-map, got \"" + *method +
                         "\"");
      scene.localization.sensors.method = *method;
    }
    if (!(*seconds >= 2 && *seconds <= 600))
      throw UsageError("--seconds: expected a number in [2, 600]");
    RunTable(scene, ParseDistances(*distances), *seconds);
  });
});

}  // namespace
}  // namespace capsim::app
