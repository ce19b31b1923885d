// The posture task in the null space of the real J_FA: it leaves the commanded wrench rate
// unchanged (< 1e-9 of its size), is not trivially zero, and lowers the posture cost.
#include <cmath>

#include <gtest/gtest.h>

#include "controller/null_space.h"
#include "controller/weighted_dls.h"
#include "controller_test_util.h"

namespace capsim::controller {
namespace {

// J_FA has rank 5: the 6th singular value is structural zero, the others are well above 1e-9 s_max.
DampingParams DefaultDampingForTest() {
  DampingParams damping;
  damping.lambda = 0.5;
  damping.task_rank = 5;
  return damping;
}

struct ArmAtNominal {
  test::NominalPose nominal;
  Eigen::MatrixXd J_FA = Eigen::MatrixXd(6, 6);
};

ArmAtNominal MakeSetup(magnetics::WrenchModel model) {
  ArmAtNominal s{test::MakeNominalPose()};
  magnetics::Wrench w;
  magnetics::WrenchJacobian J_F;
  EXPECT_TRUE(magnetics::CalcWrenchAndJacobian(model, magnetics::MagnetPair(),
                                               s.nominal.p_c - s.nominal.p_a, s.nominal.ma,
                                               s.nominal.h_c, &w, &J_F));
  Eigen::MatrixXd J_A(6, 6);
  CalcActuatorJacobian(CalcEpmJacobian(s.nominal.chain, s.nominal.q), s.nominal.ma, J_A);
  CalcForceActuatorJacobian(J_F, J_A, s.J_FA);
  return s;
}

PostureTask MakePosture(const Eigen::VectorXd& q) {
  PostureTask task;
  task.k_null = 2.0;
  task.w_J = Eigen::VectorXd::LinSpaced(6, 0.5, 2.0);
  task.q_des = q + Eigen::VectorXd::LinSpaced(6, 0.3, -0.2);
  return task;
}

TEST(NullSpacePosture, LeavesCommandedWrenchRateUnchanged) {
  for (auto model : {magnetics::WrenchModel::kDipole, magnetics::WrenchModel::kExactPoint}) {
    const ArmAtNominal s = MakeSetup(model);
    Vector6d w_x;
    w_x << 1, 1, 1, 400, 400, 400;  // torque rows favoured, as in the paper
    Eigen::VectorXd w_q_inv(6);
    w_q_inv << 1, 0.5, 0.8, 1, 0.3, 1;
    DampingParams damping = DefaultDampingForTest();
    WeightedDls dls(6);
    dls.Compute(s.J_FA, w_x, w_q_inv, damping);
    Vector6d x_dot;
    x_dot << 0.2, -0.1, 0.0, 0.002, -0.001, 0.003;  // N/s, N m/s
    Eigen::VectorXd q_task(6);
    dls.Solve(x_dot, q_task);
    NullSpacePosture posture(6);
    const Eigen::VectorXd q_null = posture.Calc(dls, MakePosture(s.nominal.q), s.nominal.q);
    const Vector6d task_rate = s.J_FA * q_task;
    // the bound: the posture term moves the wrench rate by < 1e-9 of its size
    EXPECT_LT((s.J_FA * q_null).norm(), 1e-9 * task_rate.norm());
    EXPECT_GT(q_null.norm(), 1e-3);  // rad/s: a real motion (the EPM's spin about its axis)
  }
}

TEST(NullSpacePosture, LowersPostureCostToFirstOrder) {
  const ArmAtNominal s = MakeSetup(magnetics::WrenchModel::kDipole);
  WeightedDls dls(6);
  dls.Compute(s.J_FA, Vector6d::Ones(), Eigen::VectorXd::Ones(6), DefaultDampingForTest());
  NullSpacePosture posture(6);
  const PostureTask task = MakePosture(s.nominal.q);
  const Eigen::VectorXd q_null = posture.Calc(dls, task, s.nominal.q);
  // dg/dt = grad g . q_null = -(1/k) z^T P z < 0 for the orthogonal projector (W_q = I)
  const Eigen::VectorXd grad = -task.w_J.cwiseProduct(task.q_des - s.nominal.q);
  EXPECT_LT(grad.dot(q_null), 0.0);
  const double dt = 1e-4;
  EXPECT_LT(CalcPostureCost(task, s.nominal.q + dt * q_null), CalcPostureCost(task, s.nominal.q));
}

TEST(NullSpacePosture, ZeroAtPreferredPosture) {
  const ArmAtNominal s = MakeSetup(magnetics::WrenchModel::kDipole);
  WeightedDls dls(6);
  dls.Compute(s.J_FA, Vector6d::Ones(), Eigen::VectorXd::Ones(6), DefaultDampingForTest());
  PostureTask task = MakePosture(s.nominal.q);
  task.q_des = s.nominal.q;
  NullSpacePosture posture(6);
  EXPECT_EQ(posture.Calc(dls, task, s.nominal.q).norm(), 0.0);
}

TEST(PostureTask, RejectsNegativeGainAndWrongSizes) {
  PostureTask task = MakePosture(Eigen::VectorXd::Zero(6));
  EXPECT_STREQ(ValidatePostureTask(task, 6), "");
  task.k_null = -1;
  EXPECT_STREQ(ValidatePostureTask(task, 6), "posture.k_null: expected a finite value >= 0");
  task.k_null = 1;
  EXPECT_STREQ(ValidatePostureTask(task, 5), "posture.w_J: expected one weight per joint");
}

}  // namespace
}  // namespace capsim::controller
