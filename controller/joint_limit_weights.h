#pragma once
// Joint-limit weights of Chan & Dubey (1995), paper eqs. (23)-(24), for the weighted inverse.
//   h(q)       = sum_i 1/4 (u_i - l_i)^2 / ((u_i - q_i)(q_i - l_i))                        (23)
//   dh/dq_i    = 1/4 (u_i - l_i)^2 (2 q_i - u_i - l_i) / ((u_i - q_i)^2 (q_i - l_i)^2)      (24)
//   w_i        = 1 + |dh/dq_i|  while |dh/dq_i| grows (joint moving toward a limit), else 1.
// h is 1 per joint at mid-range and tends to infinity at either limit; so does w_i, which stops the
// joint. Inverse weights are returned (W_q^-1 diagonal), exactly 0 at or beyond a limit.
// Never throws, never allocates.
#include <Eigen/Core>

namespace capsim::controller {

// Per-joint term of eq. (23); +inf at or beyond a limit. lower < upper, rad.
double CalcJointLimitCostTerm(double lower, double upper, double q);
// Eq. (24) for one joint, 1/rad; +-inf at or beyond a limit (sign: toward the nearer limit).
double CalcJointLimitCostGradient(double lower, double upper, double q);

// h(q), eq. (23). All vectors of size n.
double CalcJointLimitCost(const Eigen::Ref<const Eigen::VectorXd>& lower,
                          const Eigen::Ref<const Eigen::VectorXd>& upper,
                          const Eigen::Ref<const Eigen::VectorXd>& q);

// Stateful weights: "moving toward a limit" is judged, as Chan & Dubey do, by |dh/dq_i| having
// grown (or stayed) since the previous call; the first call after Reset() weights every joint.
class JointLimitWeights {
 public:
  explicit JointLimitWeights(int dof);
  void Reset();
  // Fills w_q_inv (size n) with 1 / w_i; 0 at or beyond a limit.
  void Update(const Eigen::Ref<const Eigen::VectorXd>& lower,
              const Eigen::Ref<const Eigen::VectorXd>& upper,
              const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::Ref<Eigen::VectorXd> w_q_inv);

 private:
  Eigen::VectorXd previous_abs_gradient_;
  bool has_previous_ = false;
};

}  // namespace capsim::controller
