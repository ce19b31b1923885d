// First-order low-pass filter on position and heading with filtered rate estimates; see the header
// for the discretization.
#include "controller/pose_filter.h"

#include <cmath>

namespace capsim::controller {
namespace {

// Smoothing factor of the backward-Euler first-order filter; 1 passes through.
double Alpha(double time_constant, double dt) { return dt / (time_constant + dt); }

// A filtered heading shorter than this (the measurement flipped against the state) restarts
// the filter from the measurement rather than renormalizing noise.
constexpr double kMinHeadingNorm = 1e-6;

}  // namespace

const char* ValidatePoseFilterParams(const PoseFilterParams& p) {
  if (!(std::isfinite(p.position_time_constant) && p.position_time_constant >= 0))
    return "filter.position_time_constant: expected a finite value >= 0 s";
  if (!(std::isfinite(p.heading_time_constant) && p.heading_time_constant >= 0))
    return "filter.heading_time_constant: expected a finite value >= 0 s";
  if (!(std::isfinite(p.velocity_time_constant) && p.velocity_time_constant >= 0))
    return "filter.velocity_time_constant: expected a finite value >= 0 s";
  return "";
}

bool PoseFilter::Update(double time, const Eigen::Vector3d& p, const Eigen::Vector3d& h) {
  const double h_norm = h.norm();
  if (!std::isfinite(time) || !p.allFinite() || !h.allFinite() || !(h_norm > 0)) return false;
  const Eigen::Vector3d h_meas = h / h_norm;
  if (!state_.initialized) {
    state_.p = p;
    state_.h = h_meas;
    state_.p_dot.setZero();
    state_.h_dot.setZero();
    state_.time = time;
    state_.initialized = true;
    return true;
  }
  const double dt = time - state_.time;
  if (!(dt > 0)) return false;

  const Eigen::Vector3d p_new = state_.p + Alpha(params_.position_time_constant, dt) * (p - state_.p);
  Eigen::Vector3d h_new = state_.h + Alpha(params_.heading_time_constant, dt) * (h_meas - state_.h);
  const double h_new_norm = h_new.norm();
  h_new = h_new_norm > kMinHeadingNorm ? Eigen::Vector3d(h_new / h_new_norm) : h_meas;

  const double beta = Alpha(params_.velocity_time_constant, dt);
  const Eigen::Vector3d p_rate = (p_new - state_.p) / dt;
  Eigen::Vector3d h_rate = (h_new - state_.h) / dt;
  state_.p_dot += beta * (p_rate - state_.p_dot);
  state_.h_dot += beta * (h_rate - state_.h_dot);
  // a unit vector's rate is perpendicular to it
  state_.h_dot -= h_new.dot(state_.h_dot) * h_new;

  state_.p = p_new;
  state_.h = h_new;
  state_.time = time;
  return true;
}

}  // namespace capsim::controller
