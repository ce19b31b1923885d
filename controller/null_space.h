#pragma once
// Null-space posture task, paper eqs. (26)-(28) with the sign of docs/controller.md:
//   g(q) = 1/2 (q_des - q)^T W_J (q_des - q),   q_dot += (I - J^+ J) k_null W_J (q_des - q),
// which lowers g without changing the task rate J q_dot (J^+ from WeightedDls::ProjectToNullSpace).
// For J_FA (6 x 6, rank 5) the null space is the EPM's spin about its own axis: the posture task
// chooses the flange orientation that the magnetic task leaves free. Never throws or allocates
// after construction.
#include <Eigen/Core>

#include "controller/weighted_dls.h"

namespace capsim::controller {

struct PostureTask {
  double k_null = 0;     // gain, 1/s; >= 0 (0 disables)
  Eigen::VectorXd w_J;   // diagonal of W_J, size n, >= 0 (dimensionless)
  Eigen::VectorXd q_des; // preferred posture, rad, size n
};

// Empty string when usable for an n-joint arm, else a one-line reason naming the field.
const char* ValidatePostureTask(const PostureTask& task, int dof);

// g(q), eq. (28).
double CalcPostureCost(const PostureTask& task, const Eigen::Ref<const Eigen::VectorXd>& q);

class NullSpacePosture {
 public:
  explicit NullSpacePosture(int dof);
  // The posture rate (I - J^+ J) k_null W_J (q_des - q) for the Jacobian last given to dls.
  // Returns a reference to internal storage (valid until the next call).
  const Eigen::VectorXd& Calc(const WeightedDls& dls, const PostureTask& task,
                              const Eigen::Ref<const Eigen::VectorXd>& q);

 private:
  Eigen::VectorXd z_;
  Eigen::VectorXd out_;
};

}  // namespace capsim::controller
