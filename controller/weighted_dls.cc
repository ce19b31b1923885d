// Weighted damped least squares through the SVD of the scaled Jacobian.
//
// Substituting J = W_x^-1/2 J_w W_q^1/2 into (J^T W_x J + lambda^2 W_q)^-1 J^T W_x gives
// W_q^-1/2 (J_w^T J_w + lambda^2 I)^-1 J_w^T W_x^1/2 = W_q^-1/2 V diag(s/(s^2+lambda^2)) U^T W_x^1/2,
// the same as the task-space form W_q^-1 J^T (J W_q^-1 J^T + lambda^2 W_x^-1)^-1 (push-through
// identity). Each singular direction is damped on its own; a zero singular value contributes nothing.
// Variable damping (Nakamura & Hanafusa 1986; Chiaverini 1997):
//   lambda^2 = lambda_0^2 + lambda_max^2 (1 - (s_min/epsilon)^2) when s_min < epsilon.
#include "controller/weighted_dls.h"

#include <cmath>

namespace capsim::controller {

const char* ValidateDampingParams(const DampingParams& p, int dof) {
  if (!(std::isfinite(p.lambda) && p.lambda >= 0)) return "damping.lambda: expected a finite value >= 0";
  if (p.variable) {
    if (!(std::isfinite(p.epsilon) && p.epsilon > 0))
      return "damping.epsilon: expected a finite value > 0 with variable damping";
    if (!(std::isfinite(p.lambda_max) && p.lambda_max >= 0))
      return "damping.lambda_max: expected a finite value >= 0";
  }
  const int max_rank = dof < 6 ? dof : 6;
  if (p.task_rank < 1 || p.task_rank > max_rank)
    return "damping.task_rank: expected 1..min(6, dof)";
  if (!(std::isfinite(p.rank_tolerance) && p.rank_tolerance > 0 && p.rank_tolerance < 1))
    return "damping.rank_tolerance: expected a value in (0, 1)";
  return "";
}

WeightedDls::WeightedDls(int dof)
    : dof_(dof),
      J_(6, dof),
      J_w_(6, dof),
      sqrt_w_q_inv_(dof),
      svd_(6, dof, Eigen::ComputeThinU | Eigen::ComputeThinV),
      singular_values_(Eigen::VectorXd::Zero(dof < 6 ? dof : 6)),
      joint_tmp_(dof) {
  J_.setZero();
  J_w_.setZero();
  sqrt_w_x_.setOnes();
  sqrt_w_q_inv_.setOnes();
}

void WeightedDls::Compute(const Eigen::Ref<const Eigen::MatrixXd>& J, const Vector6d& w_x,
                          const Eigen::Ref<const Eigen::VectorXd>& w_q_inv,
                          const DampingParams& damping) {
  J_ = J;
  sqrt_w_x_ = w_x.cwiseSqrt();
  sqrt_w_q_inv_ = w_q_inv.cwiseSqrt();
  J_w_.noalias() = sqrt_w_x_.asDiagonal() * J_ * sqrt_w_q_inv_.asDiagonal();
  svd_.compute(J_w_, Eigen::ComputeThinU | Eigen::ComputeThinV);
  singular_values_ = svd_.singularValues();

  const int k = static_cast<int>(singular_values_.size());
  const int task_index = (damping.task_rank < k ? damping.task_rank : k) - 1;
  sigma_task_min_ = singular_values_(task_index);
  double lambda2 = damping.lambda * damping.lambda;
  if (damping.variable && sigma_task_min_ < damping.epsilon) {
    const double r = sigma_task_min_ / damping.epsilon;
    lambda2 += damping.lambda_max * damping.lambda_max * (1 - r * r);
  }
  lambda_ = std::sqrt(lambda2);

  // numerical rank for the undamped projector
  const double threshold = damping.rank_tolerance * singular_values_(0);
  rank_ = 0;
  for (int i = 0; i < k; ++i) {
    if (singular_values_(i) > threshold) ++rank_;
  }
}

void WeightedDls::Solve(const Vector6d& x_dot, Eigen::Ref<Eigen::VectorXd> q_dot) const {
  const int k = static_cast<int>(singular_values_.size());
  const double lambda2 = lambda_ * lambda_;
  task_tmp_ = sqrt_w_x_.cwiseProduct(x_dot);
  coeff_tmp_.head(k).noalias() = svd_.matrixU().transpose() * task_tmp_;
  for (int i = 0; i < k; ++i) {
    const double s = singular_values_(i);
    const double denominator = s * s + lambda2;
    coeff_tmp_(i) = denominator > 0 ? coeff_tmp_(i) * s / denominator : 0.0;
  }
  joint_tmp_.noalias() = svd_.matrixV() * coeff_tmp_.head(k);
  q_dot = sqrt_w_q_inv_.cwiseProduct(joint_tmp_);
}

void WeightedDls::ProjectToNullSpace(const Eigen::Ref<const Eigen::VectorXd>& z,
                                     Eigen::Ref<Eigen::VectorXd> out) const {
  // out = z - J^+ (J z), J^+ = W_q^-1/2 V_r S_r^-1 U_r^T W_x^1/2
  task_tmp_.noalias() = J_ * z;
  task_tmp_ = sqrt_w_x_.cwiseProduct(task_tmp_);
  coeff_tmp_.head(rank_).noalias() = svd_.matrixU().leftCols(rank_).transpose() * task_tmp_;
  for (int i = 0; i < rank_; ++i) coeff_tmp_(i) /= singular_values_(i);
  joint_tmp_.noalias() = svd_.matrixV().leftCols(rank_) * coeff_tmp_.head(rank_);
  out = z - sqrt_w_q_inv_.cwiseProduct(joint_tmp_);
}

}  // namespace capsim::controller
