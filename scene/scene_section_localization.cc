// Scene section `localization` (pose feedback for the closed loop).
//   localization:
//     mode: truth-noise             # truth-noise: true capsule position + Gaussian noise (the
//                                   # paper's simulation); sensors: simulated Hall triplets + IMU
//                                   # through the estimator (controller/capsule_estimator.h)
//     noise: 0.006                  # m, truth-noise standard deviation per axis (the paper's 6 mm)
//     sensors:                      # mode sensors (every key optional; defaults in scene/scene.h)
//       method: dipole-inversion    # or field-map (the paper's map search)
//       map: {step: 0.002, extent: 0.3}      # m, field-map grid
//       hall:
//         triplets:                 # exactly two: position (m, C) and rpy (rad, axes in C)
//           - {position: [0.008, 0, 0.006], rpy: [0, 0, 0]}
//           - {position: [-0.008, 0, -0.006], rpy: [0, 0, 3.141592653589793]}
//         range: 0.266              # T per axis
//         noise: 1.0e-4             # T, 1-sigma per axis per sample
//         bias: 5.0e-5              # T, 1-sigma per axis, drawn once per run
//         resolution: 8.1e-6        # T per LSB (0: none)
//         rate: 100                 # Hz
//       imu: {position: [0, 0, 0], rpy: [0, 0, 0], rate: 100, accel_noise: 0.0125,
//             accel_bias: 0.05, gyro_noise: 8.7e-4, gyro_bias: 8.7e-3, gyro_bias_walk: 1.0e-4}
//       estimator: {field_noise: 1.0e-4, min_field: 5.0e-4, max_position_std: 0.005,
//                   max_yaw_std: 0.02, max_relative_residual: 0.02}
//       filter: {k_p: 2.0, k_i: 0.05, heading_gain: 1.0, mid_plane_width: 0.2, accel_gate: 0.2}
//
// The default figures (the scenes use them) and why:
//   Hall: a TMAG5273A2-class 3-axis Hall sensor: +-266 mT range (the capsule magnet alone puts
//     ~0.2 T on the triplets at (+-8, 0, +-6) mm, the EPM adds 80 mT at 100 mm: a smaller range
//     saturates), 16-bit output over +-266 mT = 8.1 uT LSB, ~0.1 mT rms noise per axis at 100 Hz
//     (the order such large-range parts give without averaging), 0.05 mT per-axis offset left after
//     a calibration against the capsule magnet's own field.
//   IMU: a BMI160-class 6-axis IMU at 100 Hz: accelerometer 180 ug/sqrt(Hz) over a ~50 Hz
//     bandwidth = 0.0125 m/s^2 rms, 0.05 m/s^2 (5 mg) offset after calibration; gyroscope
//     0.007 deg/s/sqrt(Hz) over 50 Hz = 8.7e-4 rad/s rms, 0.5 deg/s turn-on bias (8.7e-3 rad/s,
//     uncalibrated: the filter's integral term learns it), bias random walk 1e-4 rad/s/sqrt(s).
#include <string>

#include "scene/scene_sections.h"

namespace capsim::sim {

using scene_yaml::MapReader;
using scene_yaml::Range;

namespace {

void ParseTriplet(const scene_yaml::SourceInfo& src, const YAML::Node& node,
                  const std::string& path, HallTripletSpec* t) {
  MapReader r(src, node, path);
  // inside the 20 mm x 22 mm shell
  r.Read("position", &t->position, Range::Closed(-0.02, 0.02));
  r.Read("rpy", &t->rpy, Range::Closed(-7, 7));
  r.Finish();
}

// dt: the physics step, which the sensors' sample periods must be whole numbers of (they are
// sampled after physics steps: another period would jitter by a step, a rate other than written)
// used: the scene runs on the sensors, so a default rate that does not fit dt is an error too.
void ParseSensors(MapReader* parent, SensorsSpec* s, double dt, bool used) {
  MapReader r = parent->Map("sensors");
  if (r.Read("method", &s->method) && s->method != "dipole-inversion" && s->method != "field-map")
    r.Fail("method", "expected dipole-inversion or field-map, got '" + s->method + "'");
  {
    MapReader m = r.Map("map");
    m.Read("step", &s->map_step, Range::LeftOpen(0, 0.05));
    m.Read("extent", &s->map_extent, Range::LeftOpen(0, 2));
    m.Finish();
  }
  {
    MapReader h = r.Map("hall");
    const YAML::Node list = h.Get("triplets");
    if (list.IsDefined()) {
      if (!list.IsSequence() || list.size() != 2) {
        h.Fail("triplets", "expected a list of exactly two triplets {position, rpy}, got " +
                               scene_yaml::Describe(list));
      }
      for (std::size_t i = 0; i < 2; ++i) {
        ParseTriplet(h.src(), list[i], scene_yaml::Index(h.KeyPath("triplets"), i),
                     &s->hall.triplet[i]);
      }
    }
    h.Read("range", &s->hall.range, Range::LeftOpen(0, 100));
    h.Read("noise", &s->hall.noise, Range::Closed(0, 1));
    h.Read("bias", &s->hall.bias, Range::Closed(0, 1));
    h.Read("resolution", &s->hall.resolution, Range::Closed(0, 1));
    const bool hall_rate_given = h.Read("rate", &s->hall.rate, Range::LeftOpen(0, 1e5));
    if ((hall_rate_given || used) && !scene_yaml::RateFitsStep(s->hall.rate, dt))
      h.Fail("rate", scene_yaml::RateStepMismatch(s->hall.rate, dt) +
                         (hall_rate_given ? "" : " (the default; set localization.sensors.hall.rate)"));
    h.Finish();
    if ((s->hall.triplet[0].position - s->hall.triplet[1].position).norm() < 1e-4)
      h.Fail("triplets", "expected the two triplets at least 0.1 mm apart");
  }
  {
    MapReader m = r.Map("imu");
    ImuSpec& imu = s->imu;
    m.Read("position", &imu.position, Range::Closed(-0.02, 0.02));
    m.Read("rpy", &imu.rpy, Range::Closed(-7, 7));
    const bool imu_rate_given = m.Read("rate", &imu.rate, Range::LeftOpen(0, 1e5));
    if ((imu_rate_given || used) && !scene_yaml::RateFitsStep(imu.rate, dt))
      m.Fail("rate", scene_yaml::RateStepMismatch(imu.rate, dt) +
                         (imu_rate_given ? "" : " (the default; set localization.sensors.imu.rate)"));
    m.Read("accel_noise", &imu.accel_noise, Range::Closed(0, 100));
    m.Read("accel_bias", &imu.accel_bias, Range::Closed(0, 100));
    m.Read("gyro_noise", &imu.gyro_noise, Range::Closed(0, 10));
    m.Read("gyro_bias", &imu.gyro_bias, Range::Closed(0, 10));
    m.Read("gyro_bias_walk", &imu.gyro_bias_walk, Range::Closed(0, 10));
    m.Finish();
  }
  {
    MapReader m = r.Map("estimator");
    m.Read("field_noise", &s->field_noise, Range::Closed(0, 1));
    m.Read("min_field", &s->min_field, Range::Closed(0, 10));
    m.Read("max_position_std", &s->max_position_std, Range::LeftOpen(0, 1));
    m.Read("max_yaw_std", &s->max_yaw_std, Range::LeftOpen(0, 10));
    m.Read("max_relative_residual", &s->max_relative_residual, Range::LeftOpen(0, 10));
    m.Finish();
  }
  {
    MapReader m = r.Map("filter");
    m.Read("k_p", &s->k_p, Range::LeftOpen(0, 1e3));
    m.Read("k_i", &s->k_i, Range::Closed(0, 1e3));
    m.Read("heading_gain", &s->heading_gain, Range::Closed(0, 1e3));
    m.Read("mid_plane_width", &s->mid_plane_width, Range::LeftOpen(0, 10));
    m.Read("accel_gate", &s->accel_gate, Range::LeftOpen(0, 10));
    m.Finish();
  }
  r.Finish();
}

}  // namespace

void ParseLocalizationSection(const scene_yaml::SourceInfo& src, const YAML::Node& node,
                              Scene* scene) {
  LocalizationSpec& loc = scene->localization;
  loc = LocalizationSpec{};
  MapReader r(src, node, "localization");
  if (r.Read("mode", &loc.mode) && loc.mode != "truth-noise" && loc.mode != "sensors")
    r.Fail("mode", "expected truth-noise or sensors, got '" + loc.mode + "'");
  r.Read("noise", &loc.noise, Range::Closed(0, 1));
  ParseSensors(&r, &loc.sensors, scene->physics.dt, loc.mode == "sensors");
  r.Finish();
}

}  // namespace capsim::sim
