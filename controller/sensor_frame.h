#pragma once
// One sample of the capsule's electronics, as the capsule sends it (the paper's Section II-A: two
// Hall-effect triplets and a 6-axis IMU). This is the contract between the sensor models (sim/),
// the estimator (controller/) and the network protocol of the hardware build: raw readings in each
// sensor's own axes, SI units, no processing. Where the sensors sit in the capsule, their
// calibration and the filter gains are the estimator's parameters, not part of the sample.
#include <array>

#include <Eigen/Core>

namespace capsim::controller {

constexpr int kHallTriplets = 2;

struct SensorFrame {
  double time = 0;  // s, sample time (increasing)
  // Hall triplet k: flux density in the triplet's own axes H_k, T (after quantization and
  // clipping to its range); saturated[k] is set when any axis is at the range limit.
  std::array<Eigen::Vector3d, kHallTriplets> B_Hk = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<bool, kHallTriplets> hall_saturated = {false, false};
  // IMU, in its own axes I: specific force (m/s^2; at rest it reads +g upward) and angular rate
  // (rad/s).
  Eigen::Vector3d accel_I = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_I = Eigen::Vector3d::Zero();
};

}  // namespace capsim::controller
