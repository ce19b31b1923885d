#pragma once
// First-order low-pass filter of the capsule pose feedback (paper Section IV: "the same low pass
// filter was used in both the simulation and physical environment"), with rate estimates for the
// controller's feed-forward term J_F [p_c_dot; 0; mc_hat_dot].
//   y_k = y_{k-1} + a (x_k - y_{k-1}),  a = dt / (tau + dt)
// is the backward-Euler discretization of tau y_dot + y = x at the sample interval dt of the
// time stamps. The filtered rate (y_k - y_{k-1}) / dt equals (x_k - y_k) / tau, the continuous
// filter's own derivative; a second filter (velocity_time_constant) smooths it against noise.
// The heading is filtered as a vector and renormalized; its rate is kept perpendicular to it.
// Never throws or allocates.
#include <Eigen/Core>

namespace capsim::controller {

struct PoseFilterParams {
  double position_time_constant = 0;  // tau of the position filter, s, >= 0 (0 passes through)
  double heading_time_constant = 0;   // tau of the heading filter, s, >= 0
  double velocity_time_constant = 0;  // tau of the extra filter on both rate estimates, s, >= 0
};

// Empty string when usable, else a one-line reason naming the field.
const char* ValidatePoseFilterParams(const PoseFilterParams& params);

struct FilteredPose {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      // capsule magnet centre, m, W
  Eigen::Vector3d p_dot = Eigen::Vector3d::Zero();  // m/s, W
  Eigen::Vector3d h = Eigen::Vector3d::UnitX();     // heading, unit, W
  Eigen::Vector3d h_dot = Eigen::Vector3d::Zero();  // 1/s, W, perpendicular to h
  double time = 0;                                  // time stamp of the last sample, s
  bool initialized = false;                         // at least one sample accepted
};

class PoseFilter {
 public:
  explicit PoseFilter(const PoseFilterParams& params) : params_(params) {}
  void Reset() { state_ = FilteredPose(); }
  // Feeds one measurement: position p (m), heading h (any non-zero length), time stamp (s).
  // The first sample initializes the state with zero rates. Returns false and leaves the state
  // unchanged when the input is not finite, h is zero or time does not increase.
  bool Update(double time, const Eigen::Vector3d& p, const Eigen::Vector3d& h);
  const FilteredPose& state() const { return state_; }

 private:
  PoseFilterParams params_;
  FilteredPose state_;
};

}  // namespace capsim::controller
