#pragma once
// The capsule electronics of the sensors mode: two Hall triplets (sim/hall_sensor.h) and a 6-axis
// IMU (sim/imu_sensor.h) sampled from the World at their own rates (localization.sensors), packed
// as the raw controller::SensorFrame the capsule would send. Each sensor keeps its latest sample
// (zero-order hold) between its sample times; a frame carries the latest of each.
// Noise streams: one per sensor, seeded from the run seed (sim/gaussian_noise.h DeriveSeed), so
// the truth-noise stream and each other stream are untouched by any one of them.
#include <array>
#include <cstdint>

#include "controller/sensor_frame.h"
#include "sim/hall_sensor.h"
#include "sim/imu_sensor.h"
#include "scene/scene.h"
#include "sim/world.h"

namespace capsim::sim {

class CapsuleSensors {
 public:
  CapsuleSensors(const Scene& scene, std::uint64_t seed);

  // Samples every sensor whose next sample time has come (world.time() >= it, to 1e-9 s). Call it
  // after every physics step and before building a frame; calling twice at one time is harmless.
  void Update(const World& world);
  // The latest samples, stamped `time` (the control tick's time).
  controller::SensorFrame Frame(double time) const;

  const HallSensor& hall(int k) const { return hall_[k]; }
  const ImuSensor& imu() const { return imu_; }

 private:
  magnetics::CylinderMagnet epm_;
  double hall_period_, imu_period_;
  double next_hall_ = 0, next_imu_ = 0;
  std::array<HallSensor, controller::kHallTriplets> hall_;
  ImuSensor imu_;
  controller::SensorFrame latest_;
};

}  // namespace capsim::sim
