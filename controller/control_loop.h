#pragma once
// The closed-loop magnetic controller of paper Section III, with the signs of
// docs/controller.md, stepped at the control rate (100 Hz by default):
//   e_p = p_des - p_c (world-z part zeroed),  e_o = h_c x h_des
//   w_dot_des = [k_p e_p; k_o e_o]                                            (eq. 19)
//   w_dot_des_z += k_n (f_n_target - f_z)                 (normal-force hold, see below)
//   tau_dot_des += -k_t (tau - (tau . z) z)               (flat-capsule torque hold, see below)
//   x_dot = w_dot_des - J_F [v; 0; h_dot]                 (motion feed-forward, eq. 22)
//   q_dot = J_FA^# x_dot + (I - J_FA^+ J_FA) k_null W_J (q_des - q)          (eqs. 25-28)
// with J_FA^# the weighted damped inverse (task weights W_x, Chan-Dubey joint weights W_q), then
// a force limit (EPM motion may not raise |f| above max_force), a uniform scale to the joint
// speed limits (keeps the direction of the commanded wrench rate), q_cmd += q_dot dt and a clamp
// to the joint limits. Inputs: the capsule pose estimate (low-pass filtered here) and the
// measured joint angles; output: joint targets for the servo, with a status.
// Parameters are validated once at construction; Step never throws and never allocates.
//
// Normal-force hold (an addition to the paper): eq. (19) zeroes the barrier-normal (world z) part
// of e_p, so the commanded rate of f_z is zero, but nothing corrects f_z once the linearized,
// damped steps let it drift: in the sine experiment without the hold the EPM sinks 3 cm in 10 s,
// the attraction grows from 3 N to 20 N and friction with it. With k_n > 0 the f_z row regulates
// the predicted normal force to f_n_target (N; NaN: the value at the first step) at the rate k_n
// (1/s).
// Torque hold (an addition): the torque rows only command rates from the heading error, so the
// horizontal (pitch) torque drifts unseen while the capsule lies flat against the barrier, whose
// contact resists it, until it exceeds the contact's restoring moment and the capsule tips up
// (in the sine with k_p = 60 the capsule stands on end in the 30 mm gap). With k_t > 0 the
// horizontal part of the predicted torque is regulated to zero at the rate k_t (1/s): the capsule
// is kept in the EPM's mid-plane, where the field is horizontal, and yaw alone turns it.
// EPM height floor: when the step would take the EPM centre below min_epm_height, the smallest
// W_q-weighted change of q_dot makes its vertical rate land it on the floor (never below).
// Feed-forward source (eq. 22): the paper uses the capsule's estimated rates; with 6 mm position
// noise at 100 Hz that estimate is mostly noise, so the desired path's rates (exact, noise-free)
// may be fed forward instead: the EPM moves along with where the capsule should be.
#include <limits>
#include <string>

#include <Eigen/Core>

#include "controller/actuator_jacobian.h"
#include "controller/joint_limit_weights.h"
#include "controller/kinematic_chain.h"
#include "controller/null_space.h"
#include "controller/pose_filter.h"
#include "controller/trajectory.h"
#include "controller/weighted_dls.h"
#include "magnetics/wrench.h"

namespace capsim::controller {

enum class ControlStatus {
  kOk,
  kSingular,        // s_min / s_max of the weighted J_FA below singular_ratio (damped step taken)
  kJointLimit,      // a joint target was clamped to its position limit (step taken)
  kForceLimit,      // predicted |f| >= max_force: the EPM motion was kept from raising it
  kWeakCoupling,    // predicted |f| < min_coupling_force or |p| > max_coupling_distance: hold
  kInvalidInput,    // non-finite or inconsistent pose / joints / desired pose: hold
  kInvalidConfig,   // the loop was built from invalid parameters (see ControlLoop::error): hold
};
const char* ControlStatusName(ControlStatus status);

// J_FA has rank <= 5 (the torque about the heading is always zero), so the smallest task singular
// value is the 5th.
inline DampingParams DefaultControlDamping() {
  DampingParams damping;
  damping.task_rank = 5;
  return damping;
}

// Diagonal of W_x that makes the task dimensionless and favours heading as the paper does: rows
// scaled by 1 / (typical rate)^2, torque rows further multiplied by heading_priority (> 1 favours
// heading). force_rate_scale in N/s, torque_rate_scale in N m/s, both > 0.
inline Vector6d MakeTaskWeights(double force_rate_scale, double torque_rate_scale,
                                double heading_priority) {
  Vector6d w_x;
  w_x.head<3>().setConstant(1 / (force_rate_scale * force_rate_scale));
  w_x.tail<3>().setConstant(heading_priority / (torque_rate_scale * torque_rate_scale));
  return w_x;
}

enum class FeedForwardSource {
  kEstimate,  // the filtered estimate's p_c_dot, h_c_dot (the paper)
  kDesired,   // the trajectory's p_des_dot, h_des_dot
};
const char* FeedForwardSourceName(FeedForwardSource source);
// false if name is neither "estimate" nor "desired"
bool ParseFeedForwardSource(const char* name, FeedForwardSource* source);

struct ControlParams {
  double rate = 100;                                        // control rate, Hz, > 0
  magnetics::WrenchModel model = magnetics::WrenchModel::kDipole;  // kDipole or kExactPoint
  double k_p = 0;   // position gain: f_dot_des = k_p e_p, N/(m s), > 0
  double k_o = 0;   // heading gain: tau_dot_des = k_o e_o, N m/s, > 0
  // diagonal of W_x: force rows (1/(N/s)^2) then torque rows (1/(N m/s)^2), > 0. The paper weights
  // the torque rows higher so that the capsule turns toward its path before it is dragged.
  Vector6d w_x = Vector6d::Ones();
  DampingParams damping = DefaultControlDamping();
  bool joint_limit_weighting = true;  // Chan-Dubey W_q; false gives W_q = I
  double joint_limit_margin = 0.01;   // rad, > 0: q_cmd stays this far inside the chain's limits
  // per-joint speed limits, rad/s, > 0 and <= the chain's max_velocity; empty: the chain's
  Eigen::VectorXd max_joint_speed;
  PostureTask posture;                // null-space posture task; vectors may be empty if k_null = 0
  PoseFilterParams filter;            // low-pass filter on the pose feedback
  double feed_forward_gain = 1;       // scale of the capsule-motion term, [0, 1]
  FeedForwardSource feed_forward_source = FeedForwardSource::kEstimate;
  double k_n = 0;                     // normal-force hold rate, 1/s, >= 0 (0: the paper's f_z_dot = 0)
  double k_t = 0;                     // horizontal-torque hold rate, 1/s, >= 0 (0: the paper)
  // lowest allowed height (world z) of the EPM centre, m: the arm carries no colliders, so this is
  // what keeps the EPM out of the barrier and the patient. -inf: no limit.
  double min_epm_height = -std::numeric_limits<double>::infinity();
  double normal_force_target = std::numeric_limits<double>::quiet_NaN();  // N; NaN: first step's f_z
  double singular_ratio = 1e-4;       // (0, 1): threshold on s_task_min / s_max of weighted J_FA
  double min_coupling_force = 0;      // N, >= 0
  double max_coupling_distance = 1e300;  // |p_c - p_a| limit, m, > 0
  double max_force = 1e300;           // N, > 0: safety limit on the predicted |f|
};

// "" when params fit the chain and magnets, else a one-line reason naming the field
// ("control.k_p: expected a finite gain > 0, got -1").
std::string ValidateControlParams(const ControlParams& params, const KinematicChain& chain,
                                  const magnetics::MagnetPair& magnets);

struct PoseMeasurement {
  double time = 0;                                   // s, increasing from step to step
  Eigen::Vector3d p_c = Eigen::Vector3d::Zero();     // capsule magnet centre, m, W
  Eigen::Vector3d h_c = Eigen::Vector3d::UnitX();    // capsule heading (magnetization), W
};

struct ControlOutput {
  ControlStatus status = ControlStatus::kInvalidConfig;
  const char* message = "";         // one line naming the cause; static storage
  Eigen::VectorXd q_cmd;            // joint targets, rad (n)
  Eigen::VectorXd q_dot;            // commanded joint rate after all limits, rad/s (n)
  bool joint_limited = false;       // a target was clamped to a position limit
  bool speed_limited = false;       // q_dot was scaled down to the speed limits
  bool singular = false;
  bool force_limited = false;
  bool height_limited = false;      // the EPM's downward rate was cut at control.min_epm_height
  FilteredPose pose;                // filtered capsule pose used this step
  magnetics::Wrench wrench{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};  // predicted, W
  Eigen::Vector3d e_p = Eigen::Vector3d::Zero();  // m, W
  Eigen::Vector3d e_o = Eigen::Vector3d::Zero();  // h_c x h_des
  Vector6d w_dot_des = Vector6d::Zero();          // commanded wrench rate [N/s; N m/s]
  double normal_force_target = 0;                 // N, the f_z the hold regulates to (k_n > 0)
  Vector6d x_dot = Vector6d::Zero();              // task given to the inverse (after feed-forward)
  Vector6d w_dot_pred = Vector6d::Zero();         // J_FA q_dot + J_F [p_c_dot; 0; h_c_dot]
  double sigma_max = 0;                           // singular values of the weighted J_FA
  double sigma_task_min = 0;
  double lambda = 0;                              // damping used
};

class ControlLoop {
 public:
  // Copies everything; validates once. On invalid input ok() is false and Step holds.
  ControlLoop(const ControlParams& params, const KinematicChain& chain,
              const magnetics::MagnetPair& magnets);

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  double dt() const { return dt_; }  // 1 / rate, s
  int dof() const { return n_; }

  // Forgets the filter and the joint target; the next valid Step starts from q_meas.
  void Reset();

  // One control period. q_meas: measured joint angles (n, rad). desired: the trajectory sample at
  // pose.time. The returned reference stays valid until the next call. On kWeakCoupling,
  // kInvalidInput and kInvalidConfig the joint targets hold (q_dot = 0).
  const ControlOutput& Step(const PoseMeasurement& pose, const Eigen::VectorXd& q_meas,
                            const TrajectorySample& desired);

 private:
  const ControlOutput& Hold(ControlStatus status, const char* message);

  ControlParams params_;
  KinematicChain chain_;
  magnetics::MagnetPair magnets_;
  std::string error_;
  int n_ = 0;
  double dt_ = 0.01;
  // limits of q_cmd (margin applied) and speed limits
  Eigen::VectorXd q_min_, q_max_, weight_lower_, weight_upper_, speed_limit_;
  bool has_q_cmd_ = false;
  double f_n_target_ = 0;  // normal-force target in use (captured at the first step if NaN)
  bool has_f_n_target_ = false;

  PoseFilter filter_;
  JointLimitWeights limit_weights_;
  WeightedDls dls_;
  NullSpacePosture posture_;
  ControlOutput out_;

  // scratch, sized at construction
  Eigen::MatrixXd J_R_, J_A_, J_FA_;
  Eigen::VectorXd w_q_inv_, q_dot_, q_next_;
};

}  // namespace capsim::controller
