// Three-axis Hall sensor model (see hall_sensor.h).
#include "sim/hall_sensor.h"

#include <cmath>

#include "magnetics/cylinder_field.h"

namespace capsim::sim {

HallSensor::HallSensor(const HallTripletSpec& triplet, const HallSpec& spec,
                       const magnetics::CylinderMagnet& capsule_magnet,
                       const Eigen::Vector3d& p_CCm_C, std::uint64_t seed)
    : spec_(spec), noise_(seed) {
  p_CH_C_ = triplet.position;
  R_CH_ = PoseSpec{Eigen::Vector3d::Zero(), triplet.rpy}.ToIsometry().linear();
  B_own_C_ = magnetics::CalcCylinderField(capsule_magnet, p_CH_C_ - p_CCm_C);
  for (int i = 0; i < 3; ++i) bias_H_[i] = spec_.bias * noise_.Next();
}

HallReading HallSensor::Sample(const magnetics::CylinderMagnet& epm,
                               const Eigen::Isometry3d& X_WE, const Eigen::Isometry3d& X_WC) {
  const Eigen::Vector3d p_WH = X_WC * p_CH_C_;
  const Eigen::Vector3d B_epm_W = X_WE.linear() * magnetics::CalcCylinderField(
                                                      epm, X_WE.inverse() * p_WH);
  const Eigen::Vector3d B_C = X_WC.linear().transpose() * B_epm_W + B_own_C_;
  HallReading r;
  r.B_H = R_CH_.transpose() * B_C + bias_H_;
  for (int i = 0; i < 3; ++i) {
    double b = r.B_H[i] + spec_.noise * noise_.Next();
    if (spec_.resolution > 0) b = spec_.resolution * std::round(b / spec_.resolution);
    if (std::fabs(b) >= spec_.range) {
      b = std::copysign(spec_.range, b);
      r.saturated = true;
    }
    r.B_H[i] = b;
  }
  return r;
}

}  // namespace capsim::sim
