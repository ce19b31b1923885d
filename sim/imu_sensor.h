#pragma once
// A 6-axis IMU in the capsule: accelerometer and gyroscope in its own axes I.
//   specific force  f_I = R_IW ((v_WI(t) - v_WI(t - T)) / T - g_W) + b_a + n_a
//   angular rate    w_I = log(R_WI(t - T)^T R_WI(t)) / T + b_g(t) + n_g,
//                   b_g(t + T) = b_g(t) + sigma_w sqrt(T) n
// v_WI = v_WC + w_WC x (R_WC p_CI) is the velocity of the IMU's own point; its difference over the
// sample period T is the mean acceleration over the period, and the rotation over the period
// divided by T the mean angular rate (what an IMU's decimation filter delivers). Both matter in
// Bullet: a capsule that sticks and slips on the plate has pitch-rate spikes of ~20 rad/s lasting a
// few 1 ms steps; an instantaneous rate sampled at 100 Hz catches some of them whole and an
// orientation filter that integrates w T turns each into a ~0.2 rad error (measured: estimated
// pitch off by 0.15-0.35 rad on the line while the capsule lay flat), whereas the mean rate
// integrates to the true rotation exactly. At rest it reads +g upward. b_a and b_g(0) are drawn
// once (N(0, bias^2) per axis), the gyro bias then walks; n_a, n_g white per sample. The first
// sample, with no history, takes zero acceleration and the instantaneous rate. Deterministic for
// a seed.
#include <cstdint>

#include <Eigen/Geometry>

#include "sim/gaussian_noise.h"
#include "scene/scene.h"

namespace capsim::sim {

struct ImuReading {
  Eigen::Vector3d accel_I = Eigen::Vector3d::Zero();  // m/s^2
  Eigen::Vector3d gyro_I = Eigen::Vector3d::Zero();   // rad/s
};

class ImuSensor {
 public:
  ImuSensor(const ImuSpec& spec, const Eigen::Vector3d& gravity_W, std::uint64_t seed);

  // One sample at `time` (s): capsule pose X_WC, COM velocity v_WC and angular velocity w_WC (W).
  ImuReading Sample(double time, const Eigen::Isometry3d& X_WC, const Eigen::Vector3d& v_WC,
                    const Eigen::Vector3d& w_WC);

  const Eigen::Vector3d& gyro_bias_I() const { return gyro_bias_I_; }    // rad/s, current
  const Eigen::Vector3d& accel_bias_I() const { return accel_bias_I_; }  // m/s^2

 private:
  ImuSpec spec_;
  Eigen::Vector3d g_W_;
  Eigen::Matrix3d R_CI_;
  Eigen::Vector3d accel_bias_I_, gyro_bias_I_;
  GaussianNoise noise_;
  bool has_last_ = false;
  double last_time_ = 0;
  Eigen::Vector3d last_v_WI_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d last_R_WI_ = Eigen::Matrix3d::Identity();
};

}  // namespace capsim::sim
