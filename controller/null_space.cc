// Gradient projection (Liegeois 1977) of the posture cost g = 1/2 (q_des - q)^T W_J (q_des - q):
// -grad g = W_J (q_des - q) is projected onto the null space of the task Jacobian, so the task rate
// is untouched and g decreases to first order whenever the projection is nonzero.
#include "controller/null_space.h"

#include <cmath>

namespace capsim::controller {

const char* ValidatePostureTask(const PostureTask& task, int dof) {
  if (!(std::isfinite(task.k_null) && task.k_null >= 0))
    return "posture.k_null: expected a finite value >= 0";
  if (task.w_J.size() != dof) return "posture.w_J: expected one weight per joint";
  if (task.q_des.size() != dof) return "posture.q_des: expected one angle per joint";
  if (!task.w_J.allFinite() || (task.w_J.array() < 0).any())
    return "posture.w_J: expected finite weights >= 0";
  if (!task.q_des.allFinite()) return "posture.q_des: expected finite angles";
  return "";
}

double CalcPostureCost(const PostureTask& task, const Eigen::Ref<const Eigen::VectorXd>& q) {
  const Eigen::VectorXd e = task.q_des - q;
  return 0.5 * e.dot(task.w_J.cwiseProduct(e));
}

NullSpacePosture::NullSpacePosture(int dof)
    : z_(Eigen::VectorXd::Zero(dof)), out_(Eigen::VectorXd::Zero(dof)) {}

const Eigen::VectorXd& NullSpacePosture::Calc(const WeightedDls& dls, const PostureTask& task,
                                              const Eigen::Ref<const Eigen::VectorXd>& q) {
  z_ = task.k_null * task.w_J.cwiseProduct(task.q_des - q);
  dls.ProjectToNullSpace(z_, out_);
  return out_;
}

}  // namespace capsim::controller
