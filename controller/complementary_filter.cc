// Explicit complementary filter with the EPM heading term (see complementary_filter.h).
//
// Why e = v_meas x v_pred drives the estimate toward the truth: with the true orientation R and
// the estimate R_hat = R exp(S(theta)) (a small error theta in C), a world vector v is measured as
// v_meas = R^T v and predicted as v_pred = R_hat^T v = v_meas - theta x v_meas, so
// v_meas x v_pred = -v_meas x (theta x v_meas) = -(theta - (theta . v) v) for unit v: minus the
// error's part perpendicular to v. Adding k_P of it to the rate integrated on the right of R_hat
// gives theta_dot = -k_P theta_perp. Gravity corrects the two tilt components, a non-vertical
// heading reference the third.
#include "controller/complementary_filter.h"

#include <cmath>

namespace capsim::controller {

std::string ComplementaryFilterParams::Validate() const {
  if (!(std::isfinite(k_p) && k_p > 0)) return "filter.k_p: expected a finite gain > 0 (1/s)";
  if (!(std::isfinite(k_i) && k_i >= 0)) return "filter.k_i: expected a finite gain >= 0 (1/s^2)";
  if (!(std::isfinite(heading_gain) && heading_gain >= 0))
    return "filter.heading_gain: expected a finite weight >= 0";
  if (!(std::isfinite(gravity) && gravity > 0)) return "filter.gravity: expected m/s^2 > 0";
  if (!(std::isfinite(accel_gate) && accel_gate > 0))
    return "filter.accel_gate: expected a finite fraction > 0";
  if (!(std::isfinite(max_bias) && max_bias > 0)) return "filter.max_bias: expected rad/s > 0";
  if (!(std::isfinite(integral_error_limit) && integral_error_limit > 0))
    return "filter.integral_error_limit: expected rad > 0";
  return "";
}

Eigen::Quaterniond QuaternionFromRotationVector(const Eigen::Vector3d& theta) {
  const double angle = theta.norm();
  const double half = 0.5 * angle;
  // sin(x/2)/x by its series below 1e-4 rad (error < 1e-17)
  const double k = angle < 1e-4 ? 0.5 - angle * angle / 48.0 : std::sin(half) / angle;
  return Eigen::Quaterniond(std::cos(half), k * theta.x(), k * theta.y(), k * theta.z());
}

HeadingReference MidPlaneHeadingReference(const Eigen::Vector3d& B_C,
                                          const Eigen::Quaterniond& quat_WC,
                                          const Eigen::Matrix3d& R_WE,
                                          const Eigen::Vector3d& side_W, double remanence_sign,
                                          double mid_plane_width) {
  HeadingReference ref;
  const double b = B_C.norm();
  const Eigen::Vector3d E_z = R_WE.col(2);
  Eigen::Vector3d M_x = side_W - side_W.dot(E_z) * E_z;
  const double side_norm = M_x.norm();
  if (!(b > 0) || !(side_norm > 1e-9 * side_W.norm()) || !(mid_plane_width > 0)) return ref;
  M_x /= side_norm;
  Eigen::Matrix3d R_WM;
  R_WM.col(0) = M_x;
  R_WM.col(1) = E_z.cross(M_x);
  R_WM.col(2) = E_z;
  const Eigen::Vector3d b_hat_C = B_C / b;                                      // eq. 7
  const Eigen::Vector3d b_hat_M = R_WM.transpose() * (quat_WC * b_hat_C);       // eq. 8
  const double sign = remanence_sign < 0 ? -1.0 : 1.0;
  const Eigen::Vector3d b_bar_M(b_hat_M.x(), 0.0, -sign * std::hypot(b_hat_M.y(), b_hat_M.z()));
  ref.measured_C = b_hat_C;
  ref.reference_W = R_WM * b_bar_M;  // unit: the projection keeps the norm
  const double s = std::fabs(b_hat_M.x()) / mid_plane_width;
  ref.weight = std::exp(-0.5 * s * s);
  return ref;
}

void ComplementaryFilter::Reset(const Eigen::Quaterniond& quat_WC) {
  quat_WC_ = quat_WC.normalized();
  integral_.setZero();
  error_.setZero();
  gravity_used_ = false;
}

Eigen::Quaterniond ComplementaryFilter::Predict(double dt, const Eigen::Vector3d& omega_C) const {
  return (quat_WC_ * QuaternionFromRotationVector((omega_C + params_.k_i * integral_) * dt))
      .normalized();
}

bool ComplementaryFilter::Update(double dt, const Eigen::Vector3d& omega_C,
                                 const Eigen::Vector3d& f_C, const HeadingReference* heading) {
  if (!(std::isfinite(dt) && dt >= 0) || !omega_C.allFinite() || !f_C.allFinite()) return false;
  if (heading && (!heading->measured_C.allFinite() || !heading->reference_W.allFinite() ||
                  !std::isfinite(heading->weight))) {
    return false;
  }
  const Eigen::Matrix3d R_CW = quat_WC_.toRotationMatrix().transpose();
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  const double f = f_C.norm();
  gravity_used_ = f > 0 && std::fabs(f - params_.gravity) <= params_.accel_gate * params_.gravity;
  if (gravity_used_) e += (f_C / f).cross(R_CW.col(2));  // eq. 6: u_meas x u_pred
  if (heading && heading->weight > 0 && params_.heading_gain > 0) {
    const double n = heading->measured_C.norm() * heading->reference_W.norm();
    if (n > 0) {
      e += params_.heading_gain * heading->weight / n *
           heading->measured_C.cross(R_CW * heading->reference_W);  // eqs. 11-12
    }
  }
  error_ = e;
  if (dt == 0) return true;
  if (e.norm() <= params_.integral_error_limit) integral_ += e * dt;
  // anti-windup: the bias estimate k_i * integral stays within max_bias per axis
  if (params_.k_i > 0) {
    const double lim = params_.max_bias / params_.k_i;
    integral_ = integral_.cwiseMax(-lim).cwiseMin(lim);
  }
  const Eigen::Vector3d omega = omega_C + params_.k_p * e + params_.k_i * integral_;  // eq. 5
  quat_WC_ = (quat_WC_ * QuaternionFromRotationVector(omega * dt)).normalized();     // eq. 4
  return true;
}

}  // namespace capsim::controller
