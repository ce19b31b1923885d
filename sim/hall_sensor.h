#pragma once
// A three-axis Hall-effect sensor in the capsule (paper Section II-A): it reads the total flux
// density at its position in its own axes H,
//   B_H = R_HC (R_CW B_epm_W(p_WH) + B_own_C) + bias + noise,
// then quantizes to its resolution and clips to +-range (a clipped axis flags saturation).
// B_epm_W is the EPM's exact cylinder field (magnetics/cylinder_field.h) at the sensor's own
// position, B_own_C the capsule magnet's field there (fixed in C: the magnet moves with the
// sensor), computed once. bias: per axis, drawn once from N(0, bias^2) (what calibration leaves);
// noise: white, N(0, noise^2) per axis per sample. Deterministic for a seed.
#include <cstdint>

#include <Eigen/Geometry>

#include "magnetics/cylinder_magnet.h"
#include "sim/gaussian_noise.h"
#include "scene/scene.h"

namespace capsim::sim {

struct HallReading {
  Eigen::Vector3d B_H = Eigen::Vector3d::Zero();  // T, in H
  bool saturated = false;
};

class HallSensor {
 public:
  // triplet: mounting in C; capsule_magnet at p_CCm_C (magnetized along Cz); spec: range, noise...
  HallSensor(const HallTripletSpec& triplet, const HallSpec& spec,
             const magnetics::CylinderMagnet& capsule_magnet, const Eigen::Vector3d& p_CCm_C,
             std::uint64_t seed);

  // One sample: EPM `epm` at X_WE, capsule frame at X_WC.
  HallReading Sample(const magnetics::CylinderMagnet& epm, const Eigen::Isometry3d& X_WE,
                     const Eigen::Isometry3d& X_WC);

  const Eigen::Vector3d& p_CH_C() const { return p_CH_C_; }
  const Eigen::Matrix3d& R_CH() const { return R_CH_; }
  const Eigen::Vector3d& B_own_C() const { return B_own_C_; }  // capsule magnet's field, T
  const Eigen::Vector3d& bias_H() const { return bias_H_; }    // T

 private:
  HallSpec spec_;
  Eigen::Vector3d p_CH_C_;
  Eigen::Matrix3d R_CH_;
  Eigen::Vector3d B_own_C_;
  Eigen::Vector3d bias_H_;
  GaussianNoise noise_;
};

}  // namespace capsim::sim
