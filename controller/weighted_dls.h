#pragma once
// Weighted damped least-squares inverse of a 6 x n task Jacobian (docs/controller.md, eq. 25).
// Minimizes (x_dot - J q_dot)^T W_x (x_dot - J q_dot) + lambda^2 q_dot^T W_q q_dot, whose solution
//   q_dot = (J^T W_x J + lambda^2 W_q)^-1 J^T W_x x_dot
//         = W_q^-1 J^T (J W_q^-1 J^T + lambda^2 W_x^-1)^-1 x_dot.
// Computed through the SVD of the scaled Jacobian J_w = W_x^1/2 J W_q^-1/2 = U S V^T:
//   q_dot = W_q^-1/2 V diag(s / (s^2 + lambda^2)) U^T W_x^1/2 x_dot,
// which stays finite at rank loss (the torque about the capsule heading is always zero, so J_FA has
// rank <= 5) and lets a joint be frozen by a zero inverse weight (W_q^-1 entry 0 at a joint limit).
// lambda is in the units of the singular values of J_w. Allocation-free after construction; never throws.
#include <Eigen/Core>
#include <Eigen/SVD>

#include "controller/actuator_jacobian.h"

namespace capsim::controller {

struct DampingParams {
  double lambda = 0;          // constant damping, units of s(J_w); >= 0
  bool variable = false;      // add damping as the smallest task singular value falls below epsilon
  double epsilon = 0;         // s(J_w) below which variable damping starts; > 0 when variable
  double lambda_max = 0;      // extra damping reached at s = 0 (Nakamura & Hanafusa 1986); >= 0
  int task_rank = 6;          // singular values that can be nonzero; s_min is s[task_rank - 1]
  double rank_tolerance = 1e-9;  // s_i < rank_tolerance * s_0 counts as zero in the null-space projector
};

// Empty string when usable, else a one-line reason naming the field.
const char* ValidateDampingParams(const DampingParams& params, int dof);

class WeightedDls {
 public:
  // dof: number of columns n, 1..kMaxDof.
  explicit WeightedDls(int dof);

  // J: 6 x n. w_x: diagonal of W_x (> 0). w_q_inv: diagonal of W_q^-1 (>= 0; 0 freezes that joint).
  void Compute(const Eigen::Ref<const Eigen::MatrixXd>& J, const Vector6d& w_x,
               const Eigen::Ref<const Eigen::VectorXd>& w_q_inv, const DampingParams& damping);

  // q_dot = J^# x_dot (damped). q_dot: n-vector, preallocated.
  void Solve(const Vector6d& x_dot, Eigen::Ref<Eigen::VectorXd> q_dot) const;

  // out = (I - J^+ J) z, with J^+ the lambda -> 0 limit of J^# (numerical rank from rank_tolerance):
  // J out = 0 to rounding, and out minimizes |out - z| in the W_q metric among such motions.
  // (The damped J^# would leak lambda^2 / (s^2 + lambda^2) of z into the task.)
  void ProjectToNullSpace(const Eigen::Ref<const Eigen::VectorXd>& z,
                          Eigen::Ref<Eigen::VectorXd> out) const;

  int dof() const { return dof_; }
  const Eigen::VectorXd& singular_values() const { return singular_values_; }  // of J_w, descending
  double sigma_max() const { return singular_values_(0); }
  double sigma_task_min() const { return sigma_task_min_; }  // s[task_rank - 1]
  double lambda() const { return lambda_; }                   // damping actually used
  int numerical_rank() const { return rank_; }

 private:
  using Svd = Eigen::JacobiSVD<TaskJacobian>;
  int dof_;
  TaskJacobian J_;         // as given
  TaskJacobian J_w_;       // W_x^1/2 J W_q^-1/2
  Vector6d sqrt_w_x_;
  JointVector sqrt_w_q_inv_;
  Svd svd_;
  Eigen::VectorXd singular_values_;
  double sigma_task_min_ = 0;
  double lambda_ = 0;
  int rank_ = 0;
  // scratch
  mutable Vector6d task_tmp_;
  mutable Vector6d coeff_tmp_;
  mutable JointVector joint_tmp_;
};

}  // namespace capsim::controller
