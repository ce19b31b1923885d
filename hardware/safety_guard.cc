// Safety guard: joint speed and predicted-force limits on the targets (see safety_guard.h).
#include "hardware/safety_guard.h"

#include <cmath>
#include <limits>
#include <string>

namespace capsim::hardware {

SafetyGuard::SafetyGuard(const controller::KinematicChain& chain,
                         const magnetics::MagnetPair& magnets, magnetics::WrenchModel model,
                         const SafetyLimits& limits)
    : chain_(chain), magnets_(magnets), model_(model), limits_(limits) {}

std::string SafetyGuard::Validate(const controller::KinematicChain& chain,
                                  const SafetyLimits& limits) {
  if (limits.max_joint_speed.size() != chain.dof()) {
    return "--max-joint-speed: expected one speed per joint (" + std::to_string(chain.dof()) + ")";
  }
  for (Eigen::Index i = 0; i < limits.max_joint_speed.size(); ++i) {
    if (!(limits.max_joint_speed[i] > 0) || !std::isfinite(limits.max_joint_speed[i])) {
      return "--max-joint-speed: expected finite speeds > 0 rad/s";
    }
  }
  if (!(limits.max_force > 0)) return "--max-force: expected a force > 0 N";
  if (!(limits.dt > 0) || !std::isfinite(limits.dt)) return "control.rate: expected a rate > 0 Hz";
  return "";
}

double SafetyGuard::PredictedForce(const Eigen::VectorXd& q, const Eigen::Vector3d& p_c,
                                   const Eigen::Vector3d& h_c) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!p_c.allFinite() || !h_c.allFinite() || h_c.norm() == 0) return nan;
  const Eigen::Isometry3d X_WE = controller::CalcEpmPose(chain_, q);
  const Eigen::Vector3d p = p_c - X_WE.translation();
  const Eigen::Vector3d ma_hat = X_WE.linear().col(2);
  const Eigen::Vector3d mc_hat = h_c.normalized();
  if (*magnetics::ValidateWrenchInput(magnets_, p, ma_hat, mc_hat)) return nan;
  const magnetics::Wrench w = magnetics::CalcWrench(model_, magnets_, p, ma_hat, mc_hat);
  return w.force.allFinite() ? w.force.norm() : nan;
}

SafetyResult SafetyGuard::Apply(const Eigen::VectorXd& q_prev, const Eigen::Vector3d& p_c,
                                const Eigen::Vector3d& h_c, Eigen::VectorXd* q_cmd) const {
  SafetyResult r;
  const Eigen::Index n = q_cmd->size();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double step_max = limits_.max_joint_speed[i] * limits_.dt;
    const double step = (*q_cmd)[i] - q_prev[i];
    if (std::abs(step) > step_max * (1 + 1e-9)) {
      (*q_cmd)[i] = q_prev[i] + std::copysign(step_max, step);
      if (!r.speed_clamped) r.clamped_joint = static_cast<int>(i);
      r.speed_clamped = true;
    }
  }
  const double f_new = PredictedForce(*q_cmd, p_c, h_c);
  if (std::isnan(f_new)) return r;  // pose unknown: the speed limit is all the guard can do
  r.predicted_force = f_new;
  if (f_new > limits_.max_force) {
    const double f_prev = PredictedForce(q_prev, p_c, h_c);
    if (!(f_new < f_prev)) {  // raising it (or prev undefined): refuse the step
      *q_cmd = q_prev;
      r.force_held = true;
      r.predicted_force = std::isnan(f_prev) ? f_new : f_prev;
    }
  }
  return r;
}

}  // namespace capsim::hardware
