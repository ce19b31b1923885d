// The capsule electronics (see capsule_sensors.h).
#include "sim/capsule_sensors.h"

#include <cmath>

namespace capsim::sim {
namespace {
// stream ids under the run seed (0 is left to nothing: the truth-noise stream uses the seed itself)
constexpr std::uint64_t kHallStream0 = 101, kHallStream1 = 102, kImuStream = 103;
constexpr double kTimeSlack = 1e-9;  // s: sample times fall on physics steps up to rounding
}  // namespace

CapsuleSensors::CapsuleSensors(const Scene& scene, std::uint64_t seed)
    : epm_(scene.epm),
      hall_period_(1.0 / scene.localization.sensors.hall.rate),
      imu_period_(1.0 / scene.localization.sensors.imu.rate),
      hall_{HallSensor(scene.localization.sensors.hall.triplet[0], scene.localization.sensors.hall,
                       scene.capsule.magnet, scene.capsule.magnet_offset,
                       DeriveSeed(seed, kHallStream0)),
            HallSensor(scene.localization.sensors.hall.triplet[1], scene.localization.sensors.hall,
                       scene.capsule.magnet, scene.capsule.magnet_offset,
                       DeriveSeed(seed, kHallStream1))},
      imu_(scene.localization.sensors.imu, scene.physics.gravity, DeriveSeed(seed, kImuStream)) {}

void CapsuleSensors::Update(const World& world) {
  const double t = world.time();
  if (t + kTimeSlack >= next_hall_) {
    const Eigen::Isometry3d X_WE = world.X_WE(), X_WC = world.X_WC();
    for (int k = 0; k < controller::kHallTriplets; ++k) {
      const HallReading r = hall_[k].Sample(epm_, X_WE, X_WC);
      latest_.B_Hk[k] = r.B_H;
      latest_.hall_saturated[k] = r.saturated;
    }
    // the next sample time on the rate's own grid (no drift from float accumulation)
    next_hall_ = (std::floor((t + kTimeSlack) / hall_period_) + 1) * hall_period_;
  }
  if (t + kTimeSlack >= next_imu_) {
    const ImuReading r = imu_.Sample(t, world.X_WC(), world.v_WC(), world.w_WC());
    latest_.accel_I = r.accel_I;
    latest_.gyro_I = r.gyro_I;
    next_imu_ = (std::floor((t + kTimeSlack) / imu_period_) + 1) * imu_period_;
  }
}

controller::SensorFrame CapsuleSensors::Frame(double time) const {
  controller::SensorFrame f = latest_;
  f.time = time;
  return f;
}

}  // namespace capsim::sim
