// One control period of the force/torque Jacobian controller (paper Section III; the signs and the
// dimensionally consistent weighted inverse of docs/controller.md).
//
// The pose estimate is filtered; the wrench model gives w and J_F at p = p_c - p_a(q_meas); the
// chain gives J_R and J_A = blkdiag(I, S(ma)^T) J_R; J_FA = J_F [[-I,0],[0,I],[0,0]] J_A.
// The commanded wrench rate from the pose errors, minus the part the capsule's own motion causes,
// is the task x_dot. The weighted damped inverse maps it to q_dot; the posture task is projected
// into the null space of J_FA. Safety layers, in order: the force limit (the component of
// f_dot along f_hat is kept <= 0, first in the task, then exactly on q_dot by a W_q^-1-weighted
// projection), a uniform scaling to the speed limits (a positive scale keeps every sign of
// J_FA q_dot) and a per-joint clamp of q_cmd to the position limits less a margin.
#include "controller/control_loop.h"

#include <cmath>

#include "controller/epm_kinematics_rt.h"

namespace capsim::controller {
namespace {

bool IsPositiveFinite(double v) { return std::isfinite(v) && v > 0; }

std::string Describe(const char* field, const char* expected, double got) {
  return std::string("control.") + field + ": expected " + expected + ", got " +
         std::to_string(got);
}

}  // namespace

const char* FeedForwardSourceName(FeedForwardSource source) {
  return source == FeedForwardSource::kDesired ? "desired" : "estimate";
}

bool ParseFeedForwardSource(const char* name, FeedForwardSource* source) {
  const std::string s(name);
  if (s == "estimate") *source = FeedForwardSource::kEstimate;
  else if (s == "desired") *source = FeedForwardSource::kDesired;
  else return false;
  return true;
}

const char* ControlStatusName(ControlStatus status) {
  switch (status) {
    case ControlStatus::kOk: return "ok";
    case ControlStatus::kSingular: return "singular";
    case ControlStatus::kJointLimit: return "joint-limit";
    case ControlStatus::kForceLimit: return "force-limit";
    case ControlStatus::kWeakCoupling: return "weak-coupling";
    case ControlStatus::kInvalidInput: return "invalid-input";
    case ControlStatus::kInvalidConfig: return "invalid-config";
  }
  return "unknown";
}

std::string ValidateControlParams(const ControlParams& p, const KinematicChain& chain,
                                  const magnetics::MagnetPair& magnets) {
  const int n = chain.dof();
  if (n < 1 || n > kMaxDof) {
    return "chain: expected 1.." + std::to_string(kMaxDof) + " joints, got " + std::to_string(n);
  }
  if (!IsPositiveFinite(p.rate)) return Describe("rate", "a finite rate > 0 Hz", p.rate);
  if (p.model != magnetics::WrenchModel::kDipole && p.model != magnetics::WrenchModel::kExactPoint) {
    return std::string("control.model: expected dipole or exact-point (a model with J_F), got ") +
           magnetics::WrenchModelName(p.model);
  }
  if (!IsPositiveFinite(p.k_p)) return Describe("k_p", "a finite gain > 0 N/(m s)", p.k_p);
  if (!IsPositiveFinite(p.k_o)) return Describe("k_o", "a finite gain > 0 N m/s", p.k_o);
  for (int i = 0; i < 6; ++i) {
    if (!IsPositiveFinite(p.w_x(i))) {
      return "control.w_x[" + std::to_string(i) + "]: expected a finite weight > 0, got " +
             std::to_string(p.w_x(i));
    }
  }
  if (const char* e = ValidateDampingParams(p.damping, n); *e) return std::string("control.") + e;
  if (!IsPositiveFinite(p.joint_limit_margin))
    return Describe("joint_limit_margin", "a finite margin > 0 rad", p.joint_limit_margin);
  if (p.max_joint_speed.size() != 0 && p.max_joint_speed.size() != n) {
    return "control.max_joint_speed: expected " + std::to_string(n) + " entries, got " +
           std::to_string(p.max_joint_speed.size());
  }
  for (int i = 0; i < n; ++i) {
    const RevoluteJoint& j = chain.joints[i];
    const std::string where = "chain.joints[" + std::to_string(i) + "] (" + j.name + ")";
    if (!(std::isfinite(j.lower) && std::isfinite(j.upper) &&
          j.upper - j.lower > 2 * p.joint_limit_margin)) {
      return where + ": expected finite limits lower < upper wider than twice "
                     "control.joint_limit_margin";
    }
    if (!IsPositiveFinite(j.max_velocity)) return where + ": max_velocity: expected > 0 rad/s";
    if (!(j.axis_J.allFinite() && std::abs(j.axis_J.norm() - 1) < 1e-9))
      return where + ": axis_J: expected a unit vector";
    if (!j.X_PJ.matrix().allFinite()) return where + ": X_PJ: expected a finite transform";
    if (p.max_joint_speed.size() == n &&
        !(IsPositiveFinite(p.max_joint_speed(i)) && p.max_joint_speed(i) <= j.max_velocity)) {
      return "control.max_joint_speed[" + std::to_string(i) + "]: expected a speed in (0, " +
             std::to_string(j.max_velocity) + "] rad/s, got " + std::to_string(p.max_joint_speed(i));
    }
  }
  if (!chain.X_WA.matrix().allFinite() || !chain.X_LnT.matrix().allFinite() ||
      !chain.X_TE.matrix().allFinite()) {
    return "chain: X_WA, X_LnT and X_TE must be finite transforms";
  }
  const bool posture_empty = p.posture.w_J.size() == 0 && p.posture.q_des.size() == 0;
  if (!(posture_empty && p.posture.k_null == 0)) {
    if (const char* e = ValidatePostureTask(p.posture, n); *e) return std::string("control.") + e;
  }
  if (const char* e = ValidatePoseFilterParams(p.filter); *e) return std::string("control.") + e;
  if (!(std::isfinite(p.feed_forward_gain) && p.feed_forward_gain >= 0 && p.feed_forward_gain <= 1))
    return Describe("feed_forward_gain", "a value in [0, 1]", p.feed_forward_gain);
  if (p.feed_forward_source != FeedForwardSource::kEstimate &&
      p.feed_forward_source != FeedForwardSource::kDesired) {
    return "control.feed_forward_source: expected estimate or desired";
  }
  if (!(std::isfinite(p.k_n) && p.k_n >= 0))
    return Describe("k_n", "a finite rate >= 0 1/s", p.k_n);
  if (!(std::isfinite(p.k_t) && p.k_t >= 0))
    return Describe("k_t", "a finite rate >= 0 1/s", p.k_t);
  if (std::isnan(p.min_epm_height) || p.min_epm_height == std::numeric_limits<double>::infinity())
    return Describe("min_epm_height", "a finite height in m (or absent)", p.min_epm_height);
  if (std::isinf(p.normal_force_target))
    return Describe("normal_force_target", "a finite force in N (or absent)", p.normal_force_target);
  if (!(std::isfinite(p.singular_ratio) && p.singular_ratio > 0 && p.singular_ratio < 1))
    return Describe("singular_ratio", "a value in (0, 1)", p.singular_ratio);
  if (!(std::isfinite(p.min_coupling_force) && p.min_coupling_force >= 0))
    return Describe("min_coupling_force", "a finite force >= 0 N", p.min_coupling_force);
  if (!(p.max_coupling_distance > 0))
    return Describe("max_coupling_distance", "a distance > 0 m", p.max_coupling_distance);
  if (!(p.max_force > 0)) return Describe("max_force", "a force > 0 N", p.max_force);
  if (!(p.max_force > p.min_coupling_force))
    return Describe("max_force", "a force above control.min_coupling_force", p.max_force);
  if (!magnetics::IsValid(magnets.epm)) return "magnets.epm: expected radius, length > 0 and Br != 0";
  if (!magnetics::IsValid(magnets.capsule))
    return "magnets.capsule: expected radius, length > 0 and Br != 0";
  return "";
}

ControlLoop::ControlLoop(const ControlParams& params, const KinematicChain& chain,
                         const magnetics::MagnetPair& magnets)
    : params_(params),
      chain_(chain),
      magnets_(magnets),
      error_(ValidateControlParams(params, chain, magnets)),
      n_(chain.dof() >= 1 && chain.dof() <= kMaxDof ? chain.dof() : 1),
      filter_(params.filter),
      limit_weights_(n_),
      dls_(n_),
      posture_(n_) {
  if (IsPositiveFinite(params_.rate)) dt_ = 1.0 / params_.rate;
  q_min_ = Eigen::VectorXd::Zero(n_);
  q_max_ = Eigen::VectorXd::Zero(n_);
  weight_lower_ = Eigen::VectorXd::Zero(n_);
  weight_upper_ = Eigen::VectorXd::Zero(n_);
  speed_limit_ = Eigen::VectorXd::Zero(n_);
  if (ok()) {
    for (int i = 0; i < n_; ++i) {
      const RevoluteJoint& j = chain_.joints[i];
      weight_lower_(i) = j.lower;
      weight_upper_(i) = j.upper;
      q_min_(i) = j.lower + params_.joint_limit_margin;
      q_max_(i) = j.upper - params_.joint_limit_margin;
      speed_limit_(i) =
          params_.max_joint_speed.size() == n_ ? params_.max_joint_speed(i) : j.max_velocity;
    }
    if (params_.posture.w_J.size() != n_) params_.posture.w_J = Eigen::VectorXd::Zero(n_);
    if (params_.posture.q_des.size() != n_) params_.posture.q_des = Eigen::VectorXd::Zero(n_);
  }
  J_R_ = Eigen::MatrixXd::Zero(6, n_);
  J_A_ = Eigen::MatrixXd::Zero(6, n_);
  J_FA_ = Eigen::MatrixXd::Zero(6, n_);
  w_q_inv_ = Eigen::VectorXd::Ones(n_);
  q_dot_ = Eigen::VectorXd::Zero(n_);
  q_next_ = Eigen::VectorXd::Zero(n_);
  out_.q_cmd = Eigen::VectorXd::Zero(n_);
  out_.q_dot = Eigen::VectorXd::Zero(n_);
  if (!ok()) out_.message = "invalid controller parameters";
}

void ControlLoop::Reset() {
  filter_.Reset();
  limit_weights_.Reset();
  has_q_cmd_ = false;
  has_f_n_target_ = false;
}

const ControlOutput& ControlLoop::Hold(ControlStatus status, const char* message) {
  out_.status = status;
  out_.message = message;
  out_.q_dot.setZero();
  out_.w_dot_pred.setZero();
  out_.joint_limited = out_.speed_limited = out_.singular = out_.force_limited = false;
  out_.height_limited = false;
  return out_;
}

const ControlOutput& ControlLoop::Step(const PoseMeasurement& pose, const Eigen::VectorXd& q_meas,
                                       const TrajectorySample& desired) {
  if (!ok()) return Hold(ControlStatus::kInvalidConfig, "invalid controller parameters");
  if (q_meas.size() != n_ || !q_meas.allFinite())
    return Hold(ControlStatus::kInvalidInput, "q_meas: expected n finite joint angles");
  if (!has_q_cmd_) {
    out_.q_cmd = q_meas.cwiseMax(q_min_).cwiseMin(q_max_);
    has_q_cmd_ = true;
  }
  if (!desired.p_des.allFinite() || !desired.h_des.allFinite() || !(desired.h_des.norm() > 0))
    return Hold(ControlStatus::kInvalidInput, "desired: expected a finite pose, non-zero heading");
  if (!filter_.Update(pose.time, pose.p_c, pose.h_c)) {
    return Hold(ControlStatus::kInvalidInput,
                "pose: expected a finite position, non-zero heading and increasing time");
  }
  const FilteredPose& f = filter_.state();
  out_.pose = f;

  // kinematics at the measured joints: where the EPM really is
  Eigen::Isometry3d X_WE;
  CalcEpmPoseAndJacobianInPlace(chain_, q_meas, &X_WE, J_R_);
  const Eigen::Vector3d p_a = X_WE.translation();
  const Eigen::Vector3d ma_hat = X_WE.linear().col(2);
  const Eigen::Vector3d p = f.p - p_a;

  if (!(p.norm() <= params_.max_coupling_distance))
    return Hold(ControlStatus::kWeakCoupling, "coupling lost: capsule too far from the EPM");
  magnetics::WrenchJacobian J_F;
  magnetics::Wrench& w = out_.wrench;
  if (*magnetics::ValidateWrenchInput(magnets_, p, ma_hat, f.h) ||
      !magnetics::CalcWrenchAndJacobian(params_.model, magnets_, p, ma_hat, f.h, &w, &J_F) ||
      !w.force.allFinite() || !w.torque.allFinite() || !J_F.allFinite()) {
    return Hold(ControlStatus::kInvalidInput, "wrench model undefined at this pose");
  }
  const double force_norm = w.force.norm();
  if (force_norm < params_.min_coupling_force)
    return Hold(ControlStatus::kWeakCoupling, "coupling lost: predicted force below minimum");

  // eq. (19) with positive gains; the barrier takes the normal force
  out_.e_p = desired.p_des - f.p;
  out_.e_p.z() = 0;
  const Eigen::Vector3d h_des = desired.h_des.normalized();
  out_.e_o = f.h.cross(h_des);
  out_.w_dot_des.head<3>() = params_.k_p * out_.e_p;
  out_.w_dot_des.tail<3>() = params_.k_o * out_.e_o;
  if (!has_f_n_target_) {
    f_n_target_ = std::isnan(params_.normal_force_target) ? w.force.z() : params_.normal_force_target;
    has_f_n_target_ = true;
  }
  out_.normal_force_target = f_n_target_;
  if (params_.k_n > 0) out_.w_dot_des(2) += params_.k_n * (f_n_target_ - w.force.z());
  if (params_.k_t > 0) {
    out_.w_dot_des(3) -= params_.k_t * w.torque.x();  // the horizontal part of tau (world z up)
    out_.w_dot_des(4) -= params_.k_t * w.torque.y();
  }

  out_.force_limited = force_norm >= params_.max_force;
  const Eigen::Vector3d f_hat = force_norm > 0 ? Eigen::Vector3d(w.force / force_norm)
                                               : Eigen::Vector3d::Zero();
  if (out_.force_limited) {
    const double growth = f_hat.dot(out_.w_dot_des.head<3>());
    if (growth > 0) out_.w_dot_des.head<3>() -= growth * f_hat;
  }

  // feed-forward of the capsule's own motion, eq. (22)
  const Vector6d capsule_rate = CalcCapsuleMotionWrenchRate(J_F, f.p_dot, f.h_dot);
  if (params_.feed_forward_source == FeedForwardSource::kDesired) {
    const Vector6d path_rate = CalcCapsuleMotionWrenchRate(J_F, desired.p_des_dot, desired.h_des_dot);
    out_.x_dot = out_.w_dot_des - params_.feed_forward_gain * path_rate;
  } else {
    out_.x_dot = out_.w_dot_des - params_.feed_forward_gain * capsule_rate;
  }

  CalcActuatorJacobian(J_R_, ma_hat, J_A_);
  CalcForceActuatorJacobian(J_F, J_A_, J_FA_);
  if (params_.joint_limit_weighting) {
    limit_weights_.Update(weight_lower_, weight_upper_, out_.q_cmd, w_q_inv_);
  } else {
    w_q_inv_.setOnes();
  }
  dls_.Compute(J_FA_, params_.w_x, w_q_inv_, params_.damping);
  out_.sigma_max = dls_.sigma_max();
  out_.sigma_task_min = dls_.sigma_task_min();
  out_.lambda = dls_.lambda();
  out_.singular = !(out_.sigma_task_min >= params_.singular_ratio * out_.sigma_max) ||
                  !(out_.sigma_max > 0);

  dls_.Solve(out_.x_dot, q_dot_);
  if (params_.posture.k_null > 0) q_dot_ += posture_.Calc(dls_, params_.posture, out_.q_cmd);

  if (out_.force_limited) {
    // enforce f_hat . (J_FA q_dot) <= 0 with the smallest W_q-weighted change of q_dot
    const double growth = f_hat.dot(J_FA_.topRows<3>() * q_dot_);
    if (growth > 0) {
      double g_w_g = 0;
      for (int i = 0; i < n_; ++i) {
        const double g_i = f_hat.dot(J_FA_.col(i).head<3>());
        g_w_g += g_i * w_q_inv_(i) * g_i;
      }
      if (g_w_g > 0) {
        for (int i = 0; i < n_; ++i)
          q_dot_(i) -= growth * w_q_inv_(i) * f_hat.dot(J_FA_.col(i).head<3>()) / g_w_g;
      }
    }
  }

  // uniform scaling to the speed limits (a positive scale keeps every sign of J_FA q_dot)
  const auto scale_to_speed_limits = [this]() {
    double scale = 1;
    for (int i = 0; i < n_; ++i) {
      const double speed = std::abs(q_dot_(i));
      if (speed * scale > speed_limit_(i)) scale = speed_limit_(i) / speed;
    }
    if (scale < 1) out_.speed_limited = true;
    if (scale > 0) q_dot_ *= scale;
    return scale > 0;
  };
  out_.speed_limited = false;
  if (!q_dot_.allFinite() || !scale_to_speed_limits())
    return Hold(ControlStatus::kInvalidInput, "joint rate not finite");

  // EPM height floor, on the rate the arm will really get: the vertical EPM rate
  // v_z = J_R.row(2) q_dot may not take it below the floor within this period. Raising v_z to the
  // floor's rate, then scaling to the speed limits again, keeps v_z >= that rate (scaling shrinks a
  // downward rate and keeps an upward one upward).
  out_.height_limited = false;
  if (std::isfinite(params_.min_epm_height)) {
    const double v_z = J_R_.row(2).dot(q_dot_);
    const double v_z_min = (params_.min_epm_height - p_a.z()) / dt_;
    double g_w_g = 0;
    for (int i = 0; i < n_; ++i) g_w_g += J_R_(2, i) * w_q_inv_(i) * J_R_(2, i);
    if (v_z < v_z_min && g_w_g > 0) {
      for (int i = 0; i < n_; ++i) q_dot_(i) += (v_z_min - v_z) * w_q_inv_(i) * J_R_(2, i) / g_w_g;
      out_.height_limited = true;
      if (!q_dot_.allFinite() || !scale_to_speed_limits())
        return Hold(ControlStatus::kInvalidInput, "joint rate not finite");
    }
  }

  q_next_ = out_.q_cmd + dt_ * q_dot_;
  out_.joint_limited = false;
  for (int i = 0; i < n_; ++i) {
    if (q_next_(i) > q_max_(i)) {
      q_next_(i) = q_max_(i);
      out_.joint_limited = true;
    } else if (q_next_(i) < q_min_(i)) {
      q_next_(i) = q_min_(i);
      out_.joint_limited = true;
    }
  }
  out_.q_dot = (q_next_ - out_.q_cmd) / dt_;
  out_.q_cmd = q_next_;
  out_.w_dot_pred.noalias() = J_FA_ * out_.q_dot;
  out_.w_dot_pred += capsule_rate;  // the model's prediction, whatever the feed-forward gain

  if (out_.force_limited) {
    out_.status = ControlStatus::kForceLimit;
    out_.message = "force limit: predicted |f| at or above control.max_force";
  } else if (out_.joint_limited) {
    out_.status = ControlStatus::kJointLimit;
    out_.message = "joint limit: a joint target was clamped";
  } else if (out_.singular) {
    out_.status = ControlStatus::kSingular;
    out_.message = "singular: weighted J_FA near rank loss";
  } else {
    out_.status = ControlStatus::kOk;
    out_.message = "";
  }
  return out_;
}

}  // namespace capsim::controller
