// Chan & Dubey (1995) joint-limit weights, eqs. (23)-(24).
//
// Per joint, with a = u - q and b = q - l (both > 0 inside the range), h_i = (u - l)^2 / (4 a b).
// Since d(ab)/dq = a - b = u + l - 2q, dh_i/dq = (u - l)^2 (2q - u - l) / (4 a^2 b^2), eq. (24): zero
// at mid-range, positive toward the upper limit. At a limit the weight is infinite, represented as a
// zero inverse weight. The controller keeps its command a margin inside the limits, so a joint that
// stops near a limit keeps a finite weight and can leave again (|dh/dq| then falls, w = 1).
#include "controller/joint_limit_weights.h"

#include <cmath>
#include <limits>

namespace capsim::controller {

double CalcJointLimitCostTerm(double lower, double upper, double q) {
  const double a = upper - q;
  const double b = q - lower;
  if (!(a > 0 && b > 0)) return std::numeric_limits<double>::infinity();
  const double range = upper - lower;
  return 0.25 * range * range / (a * b);
}

double CalcJointLimitCostGradient(double lower, double upper, double q) {
  const double a = upper - q;
  const double b = q - lower;
  const double inf = std::numeric_limits<double>::infinity();
  if (!(a > 0)) return inf;
  if (!(b > 0)) return -inf;
  const double range = upper - lower;
  return 0.25 * range * range * (2 * q - upper - lower) / (a * a * b * b);
}

double CalcJointLimitCost(const Eigen::Ref<const Eigen::VectorXd>& lower,
                          const Eigen::Ref<const Eigen::VectorXd>& upper,
                          const Eigen::Ref<const Eigen::VectorXd>& q) {
  double h = 0;
  for (Eigen::Index i = 0; i < q.size(); ++i) h += CalcJointLimitCostTerm(lower(i), upper(i), q(i));
  return h;
}

JointLimitWeights::JointLimitWeights(int dof) : previous_abs_gradient_(Eigen::VectorXd::Zero(dof)) {}

void JointLimitWeights::Reset() {
  previous_abs_gradient_.setZero();
  has_previous_ = false;
}

void JointLimitWeights::Update(const Eigen::Ref<const Eigen::VectorXd>& lower,
                               const Eigen::Ref<const Eigen::VectorXd>& upper,
                               const Eigen::Ref<const Eigen::VectorXd>& q,
                               Eigen::Ref<Eigen::VectorXd> w_q_inv) {
  for (Eigen::Index i = 0; i < q.size(); ++i) {
    const double g = std::abs(CalcJointLimitCostGradient(lower(i), upper(i), q(i)));
    const bool toward_limit = !has_previous_ || g >= previous_abs_gradient_(i);
    // 1 / (1 + inf) = 0: the joint is frozen at its limit
    w_q_inv(i) = toward_limit ? 1.0 / (1.0 + g) : 1.0;
    previous_abs_gradient_(i) = g;
  }
  has_previous_ = true;
}

}  // namespace capsim::controller
