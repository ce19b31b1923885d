// Six-axis IMU model (see imu_sensor.h).
#include "sim/imu_sensor.h"

#include <cmath>

namespace capsim::sim {

ImuSensor::ImuSensor(const ImuSpec& spec, const Eigen::Vector3d& gravity_W, std::uint64_t seed)
    : spec_(spec), g_W_(gravity_W), noise_(seed) {
  R_CI_ = PoseSpec{Eigen::Vector3d::Zero(), spec_.rpy}.ToIsometry().linear();
  for (int i = 0; i < 3; ++i) accel_bias_I_[i] = spec_.accel_bias * noise_.Next();
  for (int i = 0; i < 3; ++i) gyro_bias_I_[i] = spec_.gyro_bias * noise_.Next();
}

ImuReading ImuSensor::Sample(double time, const Eigen::Isometry3d& X_WC,
                             const Eigen::Vector3d& v_WC, const Eigen::Vector3d& w_WC) {
  const Eigen::Matrix3d R_WI = X_WC.linear() * R_CI_;
  const Eigen::Matrix3d R_IW = R_WI.transpose();
  const Eigen::Vector3d v_WI = v_WC + w_WC.cross(X_WC.linear() * spec_.position);
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_I = R_IW * w_WC;
  const double T = time - last_time_;
  if (has_last_ && T > 0) {
    a_W = (v_WI - last_v_WI_) / T;
    // R_WI(t) = R_WI(t - T) exp([theta]x): theta in I, the rotation over the period
    const Eigen::AngleAxisd turn(last_R_WI_.transpose() * R_WI);
    w_I = turn.angle() / T * turn.axis();
    // the bias walks over the elapsed period
    const double step = spec_.gyro_bias_walk * std::sqrt(T);
    for (int i = 0; i < 3; ++i) gyro_bias_I_[i] += step * noise_.Next();
  }
  has_last_ = true;
  last_time_ = time;
  last_v_WI_ = v_WI;
  last_R_WI_ = R_WI;
  ImuReading r;
  r.accel_I = R_IW * (a_W - g_W_) + accel_bias_I_;
  r.gyro_I = w_I + gyro_bias_I_;
  for (int i = 0; i < 3; ++i) r.accel_I[i] += spec_.accel_noise * noise_.Next();
  for (int i = 0; i < 3; ++i) r.gyro_I[i] += spec_.gyro_noise * noise_.Next();
  return r;
}

}  // namespace capsim::sim
