#pragma once
// Explicit complementary filter for the capsule orientation (paper eqs. 3-12; Mahony et al. 2008,
// Euston et al. 2008), quaternion quat_WC mapping capsule-frame vectors to world, gravity along
// world -z:
//   q_dot = 1/2 q (x) r(omega + delta),   delta = k_P e + k_I integral(e)            (eqs. 4-5)
//   e = u_meas x u_pred + k_h w (b_meas x b_pred)                                     (eqs. 6, 12)
// u_meas = f / |f| is the measured "up" (an accelerometer at rest reads the specific force +g
// upward), u_pred = R_CW Wz the predicted one; the paper writes the same term with the downward
// gravity direction (eq. 3), which flips both vectors and leaves the cross product unchanged.
// (b_meas, b_ref_W) is a heading reference pair: a unit vector measured in C and where it should
// point in W, b_pred = R_CW b_ref_W; w in [0, 1] its weight (the mid-plane weighting of Sec. II-A).
// Each cross product v_meas x v_pred is the axis (in C) that rotates the estimate toward the
// measurement with a magnitude sin(angle): for small errors the closed loop is the first-order
// system theta_dot = -k_P theta with the integral term removing a constant gyro bias.
//
// MidPlaneHeadingReference forms the paper's heading term (eqs. 7-11) from the EPM field.
// Integration: q <- q (x) exp(1/2 (omega + delta) dt), exact for a rate constant over dt, then
// renormalized. Never throws or allocates.
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace capsim::controller {

struct ComplementaryFilterParams {
  double k_p = 2.0;   // proportional gain, 1/s, > 0: the error's time constant is 1/k_p
  double k_i = 0.05;  // integral gain (gyro-bias estimate), 1/s^2, >= 0
  double heading_gain = 1.0;  // k_h, weight of the heading term against gravity, >= 0
  // The gravity term is skipped when | |f| - g | > accel_gate * g: under acceleration the
  // specific force is not gravity.
  double gravity = 9.81;      // m/s^2, > 0
  double accel_gate = 0.2;    // fraction, > 0
  double max_bias = 0.5;      // rad/s, > 0: the integral state is clamped to it (anti-windup)
  // The integral runs only while |e| <= integral_error_limit (rad, > 0): a large start-up error
  // is not a gyro bias, and a bias wound up from it would take ~1/k_i s to unlearn.
  double integral_error_limit = 0.05;
  // "" when usable, else a one-line reason naming the field.
  std::string Validate() const;
};

// A reference direction for the heading term.
struct HeadingReference {
  Eigen::Vector3d measured_C = Eigen::Vector3d::UnitX();  // unit, measured in C
  Eigen::Vector3d reference_W = Eigen::Vector3d::UnitX(); // unit, where it points in W
  double weight = 0;                                      // [0, 1]; 0 disables the term
};

// The paper's magnetic heading term (eqs. 7-11), generalized to any EPM pose. Frame M: M_z = E_z,
// M_x the direction from the EPM axis toward the capsule's known side (side_W, e.g. -Wz: the
// capsule below the EPM) made perpendicular to E_z, M_y = M_z x M_x. The unit field b_hat^C
// (eq. 7), rotated into M with the current estimate (eq. 8), is projected onto
//   b_bar^M = [b_x, 0, -sign(Br) sqrt(b_y^2 + b_z^2)]                                  (eq. 9)
// i.e. its azimuthal part is removed: an axisymmetric field has no component along M_y at points
// of the M_x-M_z half-plane, and in the mid-plane it points along -sign(Br) E_z whatever the
// azimuth. The paper prints +sqrt: that is its convention for the field's sign in the mid-plane;
// keeping the physical sign makes the 180-degree-off estimate unstable instead of a second
// equilibrium. Returned as measured_C = b_hat^C with reference_W = R_WM b_bar^M, so that
// b_pred = R_CW reference_W is eq. 10 and the filter's cross product is eq. 11. Weight: the
// field's radial fraction s = |b_hat . M_x| is ~3 dz / rho at a distance dz from the mid-plane
// (dipole), and s is unchanged by a yaw error when M_x is vertical, so
//   w = exp(-(s / mid_plane_width)^2 / 2)
// measures the proximity to the mid-plane without trusting the heading being corrected.
// Returns weight 0 when the field, E_z or the side are degenerate (b = 0, side parallel to E_z).
//   B_C        measured EPM field in C, T (any magnitude > 0)
//   quat_WC    the current orientation estimate
//   R_WE       EPM orientation from forward kinematics
//   side_W     a vector toward the capsule's side of the EPM, W
//   remanence_sign  sign of the EPM's Br (+1 or -1)
//   mid_plane_width  > 0, dimensionless (radial fraction at which w = exp(-1/2))
HeadingReference MidPlaneHeadingReference(const Eigen::Vector3d& B_C,
                                          const Eigen::Quaterniond& quat_WC,
                                          const Eigen::Matrix3d& R_WE,
                                          const Eigen::Vector3d& side_W, double remanence_sign,
                                          double mid_plane_width);

class ComplementaryFilter {
 public:
  explicit ComplementaryFilter(const ComplementaryFilterParams& params = {}) : params_(params) {}

  // Sets the orientation estimate (normalized) and clears the bias estimate.
  void Reset(const Eigen::Quaterniond& quat_WC);
  // Sets the orientation estimate (normalized), keeping the bias estimate.
  void SetOrientation(const Eigen::Quaterniond& quat_WC) { quat_WC_ = quat_WC.normalized(); }

  // One update over dt (s, >= 0; 0 only applies nothing) with the gyro rate omega_C (rad/s, C),
  // the specific force f_C (m/s^2, C) and an optional heading reference (nullptr or weight 0:
  // none). Returns false, changing nothing, on non-finite input or negative dt.
  bool Update(double dt, const Eigen::Vector3d& omega_C, const Eigen::Vector3d& f_C,
              const HeadingReference* heading);

  // The orientation after integrating omega_C - bias over dt without correction (the prior for
  // a measurement taken at the end of the interval).
  Eigen::Quaterniond Predict(double dt, const Eigen::Vector3d& omega_C) const;

  const Eigen::Quaterniond& quat_WC() const { return quat_WC_; }
  // Estimated gyro bias, rad/s, C: minus the integral term (the gyro reads omega + bias).
  Eigen::Vector3d bias() const { return -params_.k_i * integral_; }
  // The error e of the last update (C) and whether its gravity term was used.
  const Eigen::Vector3d& error() const { return error_; }
  bool gravity_used() const { return gravity_used_; }
  const ComplementaryFilterParams& params() const { return params_; }

 private:
  ComplementaryFilterParams params_;
  Eigen::Quaterniond quat_WC_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();  // integral of e, rad
  Eigen::Vector3d error_ = Eigen::Vector3d::Zero();
  bool gravity_used_ = false;
};

// exp of a rotation vector (rad) as a unit quaternion; exact, stable at 0.
Eigen::Quaterniond QuaternionFromRotationVector(const Eigen::Vector3d& theta);

}  // namespace capsim::controller
