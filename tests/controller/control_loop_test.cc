// ControlLoop::Step on consistent inputs at the paper-like nominal pose (controller_test_util.h):
// the EPM moves so that the predicted wrench rate has the commanded sign and matches the wrench
// change of the commanded joint step; the posture task leaves it unchanged; limits and statuses
// trigger; validation names the field; and Step never allocates (malloc is interposed in this
// file: Eigen allocates through malloc, not operator new).

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "controller/control_loop.h"
#include "controller_test_util.h"

#include "tests/common/malloc_interposer.h"

namespace capsim::controller {
namespace {

using magnetics::WrenchModel;
using ::testing::HasSubstr;

class AllocationCounter {
 public:
  AllocationCounter() {
    g_allocations = 0;
    g_counting = true;
  }
  ~AllocationCounter() { g_counting = false; }
  long count() const { return g_allocations.load(); }
};

class ControlLoopTest : public ::testing::TestWithParam<WrenchModel> {
 protected:
  test::NominalPose nominal_ = test::MakeNominalPose();
};

TEST_P(ControlLoopTest, PredictedWrenchRateHasCommandedSign) {
  const Eigen::Vector3d offsets[4] = {{0.005, 0, 0}, {-0.005, 0, 0}, {0, 0.005, 0}, {0, -0.005, 0}};
  for (const Eigen::Vector3d& offset : offsets) {
    ControlLoop loop(test::LoopParams(GetParam()), nominal_.chain, magnetics::MagnetPair());
    ASSERT_TRUE(loop.ok()) << loop.error();
    const ControlOutput& out = loop.Step(test::PoseAt(0, nominal_.p_c, nominal_.h_c), nominal_.q,
                                         test::DesiredAt(nominal_.p_c + offset, nominal_.h_c));
    ASSERT_EQ(out.status, ControlStatus::kOk) << out.message;
    EXPECT_GT((out.q_cmd - nominal_.q).norm(), 0.0);  // the EPM moves
    // the force rate points along the position error it was asked to reduce
    const Eigen::Vector3d f_dot = out.w_dot_pred.head<3>();
    EXPECT_GT(f_dot.dot(offset.normalized()), 0.5 * f_dot.norm()) << offset.transpose();
    // and the damped inverse never opposes the task in the W_x metric
    EXPECT_GT(out.w_dot_pred.dot(test::LoopParams().w_x.cwiseProduct(out.w_dot_des)), 0.0);
  }
  for (double yaw : {0.1, -0.1}) {
    ControlLoop loop(test::LoopParams(GetParam()), nominal_.chain, magnetics::MagnetPair());
    const Eigen::Vector3d h_des = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * nominal_.h_c;
    const ControlOutput& out =
        loop.Step(test::PoseAt(0, nominal_.p_c, nominal_.h_c), nominal_.q, test::DesiredAt(nominal_.p_c, h_des));
    ASSERT_EQ(out.status, ControlStatus::kOk) << out.message;
    // the torque rate turns the capsule toward h_des (about +z for a positive yaw)
    EXPECT_GT(out.w_dot_pred(5) * yaw, 0.0);
    EXPECT_GT(out.w_dot_pred.tail<3>().dot(out.e_o.normalized()),
              0.5 * out.w_dot_pred.tail<3>().norm());
  }
}

// The linear prediction J_FA q_dot equals the wrench change of actually moving the arm to q_cmd
// (first order: |dq| ~ 1e-3 rad gives a ~1e-2 relative remainder; 5e-2 bound).
TEST_P(ControlLoopTest, PredictionMatchesWrenchChangeOfCommandedStep) {
  ControlLoop loop(test::LoopParams(GetParam()), nominal_.chain, magnetics::MagnetPair());
  const Eigen::Vector3d h_des = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()) * nominal_.h_c;
  const ControlOutput& out = loop.Step(test::PoseAt(0, nominal_.p_c, nominal_.h_c), nominal_.q,
                                       test::DesiredAt(nominal_.p_c + Eigen::Vector3d(0.003, 0.002, 0), h_des));
  ASSERT_EQ(out.status, ControlStatus::kOk) << out.message;
  const Vector6d dw = test::WrenchAtJoints(GetParam(), nominal_.chain, out.q_cmd, nominal_.p_c,
                                           nominal_.h_c) -
                      test::WrenchAtJoints(GetParam(), nominal_.chain, nominal_.q, nominal_.p_c,
                                           nominal_.h_c);
  EXPECT_LT((dw / loop.dt() - out.w_dot_pred).norm(), 5e-2 * out.w_dot_pred.norm());
}

// The posture task changes q_dot but not the wrench rate (speed limits inactive so that nothing
// rescales): the null-space task's 1e-9 bound, at the loop level.
TEST_P(ControlLoopTest, PostureTaskDoesNotChangePredictedWrenchRate) {
  ControlParams plain = test::LoopParams(GetParam());
  plain.max_joint_speed.resize(0);  // the chain's maxima: far above these rates
  ControlParams with_posture = plain;
  with_posture.posture.k_null = 0.5;
  with_posture.posture.w_J = Eigen::VectorXd::Ones(6);
  with_posture.posture.q_des = nominal_.q + Eigen::VectorXd::Constant(6, 0.2);
  ControlLoop a(plain, nominal_.chain, magnetics::MagnetPair());
  ControlLoop b(with_posture, nominal_.chain, magnetics::MagnetPair());
  ASSERT_TRUE(b.ok()) << b.error();
  const TrajectorySample desired = test::DesiredAt(nominal_.p_c + Eigen::Vector3d(0.004, -0.001, 0),
                                           nominal_.h_c);
  const ControlOutput& oa = a.Step(test::PoseAt(0, nominal_.p_c, nominal_.h_c), nominal_.q, desired);
  const ControlOutput& ob = b.Step(test::PoseAt(0, nominal_.p_c, nominal_.h_c), nominal_.q, desired);
  ASSERT_FALSE(oa.speed_limited || ob.speed_limited);
  EXPECT_GT((oa.q_dot - ob.q_dot).norm(), 1e-3);  // rad/s: the posture task is active
  EXPECT_LT((oa.w_dot_pred - ob.w_dot_pred).norm(), 1e-9 * oa.w_dot_pred.norm());
}

INSTANTIATE_TEST_SUITE_P(Models, ControlLoopTest,
                         ::testing::Values(WrenchModel::kDipole, WrenchModel::kExactPoint),
                         [](const auto& info) {
                           return info.param == WrenchModel::kDipole ? "Dipole" : "ExactPoint";
                         });

TEST(ControlLoop, SpeedLimitScalesUniformlyKeepingDirection) {
  const test::NominalPose nominal = test::MakeNominalPose();
  ControlParams slow = test::LoopParams();
  slow.max_joint_speed = Eigen::VectorXd::Constant(6, 1e-3);
  ControlParams fast = test::LoopParams();
  fast.max_joint_speed.resize(0);
  ControlLoop a(slow, nominal.chain, magnetics::MagnetPair());
  ControlLoop b(fast, nominal.chain, magnetics::MagnetPair());
  const TrajectorySample desired = test::DesiredAt(nominal.p_c + Eigen::Vector3d(0.01, 0.01, 0), nominal.h_c);
  const ControlOutput& oa = a.Step(test::PoseAt(0, nominal.p_c, nominal.h_c), nominal.q, desired);
  const ControlOutput& ob = b.Step(test::PoseAt(0, nominal.p_c, nominal.h_c), nominal.q, desired);
  ASSERT_TRUE(oa.speed_limited);
  ASSERT_FALSE(ob.speed_limited);
  EXPECT_LE(oa.q_dot.cwiseAbs().maxCoeff(), 1e-3 * (1 + 1e-12));
  EXPECT_NEAR(oa.q_dot.normalized().dot(ob.q_dot.normalized()), 1.0, 1e-12);
  EXPECT_EQ(oa.status, ControlStatus::kOk);
}

TEST(ControlLoop, JointTargetsIntegrateRateAndStayInsideLimits) {
  const test::NominalPose nominal = test::MakeNominalPose();
  KinematicChain tight = nominal.chain;
  const double margin = test::LoopParams().joint_limit_margin;
  for (int i = 0; i < 6; ++i) {
    tight.joints[i].lower = nominal.q(i) - margin - 2e-5;
    tight.joints[i].upper = nominal.q(i) + margin + 2e-5;
  }
  ControlLoop loop(test::LoopParams(), tight, magnetics::MagnetPair());
  ASSERT_TRUE(loop.ok()) << loop.error();
  bool saw_limit = false;
  Eigen::VectorXd q = nominal.q;
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd previous = loop.Step(test::PoseAt(k * 0.01, nominal.p_c, nominal.h_c), q,
                                               test::DesiredAt(nominal.p_c + Eigen::Vector3d(0.02, 0, 0),
                                                       nominal.h_c)).q_cmd;
    const ControlOutput& out = loop.Step(test::PoseAt(k * 0.01 + 0.005, nominal.p_c, nominal.h_c), q,
                                         test::DesiredAt(nominal.p_c + Eigen::Vector3d(0.02, 0, 0),
                                                 nominal.h_c));
    EXPECT_LT((out.q_cmd - previous - loop.dt() * out.q_dot).norm(), 1e-15);
    for (int i = 0; i < 6; ++i) {
      EXPECT_GE(out.q_cmd(i), tight.joints[i].lower + margin - 1e-15);
      EXPECT_LE(out.q_cmd(i), tight.joints[i].upper - margin + 1e-15);
    }
    if (out.status == ControlStatus::kJointLimit) {
      saw_limit = true;
      EXPECT_TRUE(out.joint_limited);
    }
    q = out.q_cmd;  // an ideal servo
  }
  EXPECT_TRUE(saw_limit);
}

TEST(ControlLoop, HoldsOnWeakCoupling) {
  const test::NominalPose nominal = test::MakeNominalPose();
  ControlParams params = test::LoopParams();
  params.min_coupling_force = 0.05;  // N; the nominal pose gives ~1 N, 0.5 m away ~1e-3 N
  ControlLoop loop(params, nominal.chain, magnetics::MagnetPair());
  const ControlOutput& near = loop.Step(test::PoseAt(0, nominal.p_c, nominal.h_c), nominal.q,
                                        test::DesiredAt(nominal.p_c, nominal.h_c));
  ASSERT_EQ(near.status, ControlStatus::kOk) << near.message;
  const Eigen::VectorXd q_cmd = near.q_cmd;
  ControlLoop far_loop(params, nominal.chain, magnetics::MagnetPair());
  const Eigen::Vector3d far = nominal.p_c + Eigen::Vector3d(0.5, 0, 0);
  const ControlOutput& out = far_loop.Step(test::PoseAt(0, far, nominal.h_c), nominal.q,
                                           test::DesiredAt(nominal.p_c, nominal.h_c));
  EXPECT_EQ(out.status, ControlStatus::kWeakCoupling);
  EXPECT_THAT(out.message, HasSubstr("coupling lost"));
  EXPECT_EQ(out.q_dot.norm(), 0.0);
  EXPECT_EQ(out.q_cmd, nominal.q);  // held
  params.min_coupling_force = 0;
  params.max_coupling_distance = 0.3;  // m
  ControlLoop distance_loop(params, nominal.chain, magnetics::MagnetPair());
  EXPECT_EQ(distance_loop.Step(test::PoseAt(0, far, nominal.h_c), nominal.q,
                               test::DesiredAt(nominal.p_c, nominal.h_c)).status,
            ControlStatus::kWeakCoupling);
  EXPECT_EQ(q_cmd.size(), 6);
}

TEST(ControlLoop, HoldsOnInvalidInput) {
  const test::NominalPose nominal = test::MakeNominalPose();
  ControlLoop loop(test::LoopParams(), nominal.chain, magnetics::MagnetPair());
  const TrajectorySample desired = test::DesiredAt(nominal.p_c + Eigen::Vector3d(0.01, 0, 0), nominal.h_c);
  const Eigen::VectorXd q1 = loop.Step(test::PoseAt(0, nominal.p_c, nominal.h_c), nominal.q, desired).q_cmd;
  const Eigen::Vector3d nan(NAN, 0, 0);
  Eigen::VectorXd q_nan = nominal.q;
  q_nan(2) = NAN;
  struct Case {
    PoseMeasurement pose;
    Eigen::VectorXd q;
    TrajectorySample desired;
  };
  const Case cases[] = {
      {test::PoseAt(0.01, nan, nominal.h_c), nominal.q, desired},
      {test::PoseAt(0.01, nominal.p_c, Eigen::Vector3d::Zero()), nominal.q, desired},
      {test::PoseAt(0.0, nominal.p_c, nominal.h_c), nominal.q, desired},  // time did not increase
      {test::PoseAt(0.01, nominal.p_c, nominal.h_c), q_nan, desired},
      {test::PoseAt(0.01, nominal.p_c, nominal.h_c), nominal.q.head(5), desired},
      {test::PoseAt(0.01, nominal.p_c, nominal.h_c), nominal.q, test::DesiredAt(nan, nominal.h_c)},
  };
  for (const Case& c : cases) {
    const ControlOutput& out = loop.Step(c.pose, c.q, c.desired);
    EXPECT_EQ(out.status, ControlStatus::kInvalidInput) << out.message;
    EXPECT_EQ(out.q_cmd, q1);
    EXPECT_EQ(out.q_dot.norm(), 0.0);
  }
  // and recovers on the next valid input
  EXPECT_EQ(loop.Step(test::PoseAt(0.01, nominal.p_c, nominal.h_c), nominal.q, desired).status,
            ControlStatus::kOk);
}

TEST(ControlLoop, ForceLimitKeepsEpmFromRaisingForce) {
  const test::NominalPose nominal = test::MakeNominalPose();
  const double f_now = test::WrenchAtJoints(WrenchModel::kDipole, nominal.chain, nominal.q,
                                            nominal.p_c, nominal.h_c).head<3>().norm();
  int cases_raising = 0;
  for (const Eigen::Vector3d& offset :
       {Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d(-0.01, 0, 0), Eigen::Vector3d(0, 0.01, 0),
        Eigen::Vector3d(0, -0.01, 0)}) {
    const TrajectorySample desired = test::DesiredAt(nominal.p_c + offset, nominal.h_c);
    ControlLoop free_loop(test::LoopParams(), nominal.chain, magnetics::MagnetPair());
    const ControlOutput& unlimited = free_loop.Step(test::PoseAt(0, nominal.p_c, nominal.h_c), nominal.q,
                                                    desired);
    const Eigen::Vector3d f_hat = unlimited.wrench.force.normalized();
    if (f_hat.dot(unlimited.w_dot_pred.head<3>()) > 0) ++cases_raising;
    ControlParams params = test::LoopParams();
    params.max_force = 0.99 * f_now;
    ControlLoop loop(params, nominal.chain, magnetics::MagnetPair());
    const ControlOutput& out = loop.Step(test::PoseAt(0, nominal.p_c, nominal.h_c), nominal.q, desired);
    EXPECT_EQ(out.status, ControlStatus::kForceLimit);
    EXPECT_TRUE(out.force_limited);
    // d|f|/dt = f_hat . f_dot <= 0 to roundoff of |f_dot| ~ 0.1 N/s
    EXPECT_LE(f_hat.dot(out.w_dot_pred.head<3>()), 1e-12) << offset.transpose();
  }
  EXPECT_GT(cases_raising, 0);  // without the limit some of these commands raise |f|
}

TEST(ControlLoop, ReportsSingularBelowThreshold) {
  const test::NominalPose nominal = test::MakeNominalPose();
  ControlParams params = test::LoopParams();
  params.singular_ratio = 0.999;  // every real J_FA is below this
  ControlLoop loop(params, nominal.chain, magnetics::MagnetPair());
  const ControlOutput& out = loop.Step(test::PoseAt(0, nominal.p_c, nominal.h_c), nominal.q,
                                       test::DesiredAt(nominal.p_c + Eigen::Vector3d(0.003, 0, 0),
                                               nominal.h_c));
  EXPECT_EQ(out.status, ControlStatus::kSingular);
  EXPECT_LT(out.sigma_task_min, 0.999 * out.sigma_max);
  EXPECT_GT(out.q_dot.norm(), 0.0);  // a damped step is still taken
  ControlLoop normal(test::LoopParams(), nominal.chain, magnetics::MagnetPair());
  EXPECT_EQ(normal.Step(test::PoseAt(0, nominal.p_c, nominal.h_c), nominal.q,
                        test::DesiredAt(nominal.p_c + Eigen::Vector3d(0.003, 0, 0), nominal.h_c)).status,
            ControlStatus::kOk);
}

TEST(ControlLoop, RejectsBadParametersNamingTheField) {
  const KinematicChain chain = test::MakeTestArm();
  const magnetics::MagnetPair magnets;
  struct Case {
    void (*edit)(ControlParams*);
    const char* expected;
  };
  const Case cases[] = {
      {[](ControlParams* p) { p->k_p = -20; }, "control.k_p: expected a finite gain > 0"},
      {[](ControlParams* p) { p->k_p = 0; }, "control.k_p: expected a finite gain > 0"},
      {[](ControlParams* p) { p->k_o = 0; }, "control.k_o: expected a finite gain > 0"},
      {[](ControlParams* p) { p->rate = 0; }, "control.rate: expected a finite rate > 0 Hz"},
      {[](ControlParams* p) { p->model = WrenchModel::kExact; }, "control.model: expected dipole"},
      {[](ControlParams* p) { p->w_x(4) = -1; }, "control.w_x[4]: expected a finite weight > 0"},
      {[](ControlParams* p) { p->damping.lambda = -1; }, "control.damping.lambda"},
      {[](ControlParams* p) { p->max_joint_speed(2) = 100; }, "control.max_joint_speed[2]"},
      {[](ControlParams* p) { p->max_joint_speed.resize(3); }, "control.max_joint_speed: expected 6"},
      {[](ControlParams* p) { p->joint_limit_margin = 4; }, "chain.joints[0] (joint1)"},
      {[](ControlParams* p) { p->posture.k_null = 1; }, "control.posture.w_J"},
      {[](ControlParams* p) { p->feed_forward_gain = 2; }, "control.feed_forward_gain"},
      {[](ControlParams* p) { p->filter.heading_time_constant = -1; },
       "control.filter.heading_time_constant"},
      {[](ControlParams* p) { p->max_force = 0; }, "control.max_force"},
  };
  for (const Case& c : cases) {
    ControlParams params = test::LoopParams();
    c.edit(&params);
    ControlLoop loop(params, chain, magnets);
    EXPECT_FALSE(loop.ok());
    EXPECT_THAT(loop.error(), HasSubstr(c.expected));
    EXPECT_EQ(loop.Step(test::PoseAt(0, Eigen::Vector3d(0.45, 0, 0.05), Eigen::Vector3d::UnitX()),
                        Eigen::VectorXd::Zero(6), test::DesiredAt(Eigen::Vector3d(0.45, 0, 0.05),
                                                          Eigen::Vector3d::UnitX())).status,
              ControlStatus::kInvalidConfig);
  }
  EXPECT_EQ(ValidateControlParams(test::LoopParams(), chain, magnets), "");
  magnetics::MagnetPair bad = magnets;
  bad.epm.radius = 0;
  EXPECT_THAT(ValidateControlParams(test::LoopParams(), chain, bad), HasSubstr("magnets.epm"));
}

// Steps along the paper's sine with a moving, noisy-free pose, through every status path, both
// models: no heap allocation at all, from the very first step.
TEST(ControlLoop, StepNeverAllocates) {
  const test::NominalPose nominal = test::MakeNominalPose();
  SineParams sine;
  sine.start = nominal.p_c;
  sine.amplitude = 0.055;
  sine.wavelength = 0.2;
  sine.along_track_length = 0.2;
  sine.speed = 0.005;
  std::string error;
  const std::unique_ptr<Trajectory> traj = MakeSineTrajectory(sine, &error);
  ASSERT_TRUE(traj) << error;
  for (WrenchModel model : {WrenchModel::kDipole, WrenchModel::kExactPoint}) {
    ControlParams params = test::LoopParams(model);
    params.posture.k_null = 0.2;
    params.posture.w_J = Eigen::VectorXd::Ones(6);
    params.posture.q_des = nominal.q;
    params.damping.variable = true;
    params.damping.epsilon = 1.0;
    params.damping.lambda_max = 0.2;
    params.min_coupling_force = 0.01;
    ControlLoop loop(params, nominal.chain, magnetics::MagnetPair());
    ASSERT_TRUE(loop.ok()) << loop.error();
    Eigen::VectorXd q = nominal.q;
    const Eigen::Vector3d far = nominal.p_c + Eigen::Vector3d(1, 0, 0);
    const Eigen::Vector3d nan(NAN, NAN, NAN);
    long allocations = 0;
    int statuses_seen = 0;
    {
      AllocationCounter counter;
      for (int k = 0; k < 200; ++k) {
        const double t = 0.01 * k;
        const TrajectorySample desired = traj->Sample(t);
        // a stretch far away (the filter follows it within a few steps), then one bad sample
        const bool away = k % 100 >= 17 && k % 100 < 37;
        const Eigen::Vector3d p_c = away ? far : (k % 50 == 41 ? nan : desired.p_des);
        const ControlOutput& out = loop.Step(test::PoseAt(t, p_c, desired.h_des), q, desired);
        statuses_seen |= 1 << static_cast<int>(out.status);
        q = out.q_cmd;
      }
      allocations = counter.count();
    }
    EXPECT_EQ(allocations, 0) << magnetics::WrenchModelName(model);
    EXPECT_TRUE(statuses_seen & (1 << static_cast<int>(ControlStatus::kOk)));
    EXPECT_TRUE(statuses_seen & (1 << static_cast<int>(ControlStatus::kWeakCoupling)));
    EXPECT_TRUE(statuses_seen & (1 << static_cast<int>(ControlStatus::kInvalidInput)));
  }
  // the inverse alone, for arms other than 6 joints (n > 6 takes JacobiSVD's QR preconditioner)
  for (int n : {3, 7, 12}) {
    WeightedDls dls(n);
    const Eigen::MatrixXd J = Eigen::MatrixXd::Random(6, n);
    const Eigen::VectorXd w_q_inv = Eigen::VectorXd::Ones(n), z = Eigen::VectorXd::Ones(n);
    Eigen::VectorXd q_dot(n), null(n);
    DampingParams damping;
    damping.lambda = 0.1;
    damping.task_rank = n < 6 ? n : 6;
    AllocationCounter counter;
    dls.Compute(J, Vector6d::Ones(), w_q_inv, damping);
    dls.Solve(Vector6d::Ones(), q_dot);
    dls.ProjectToNullSpace(z, null);
    EXPECT_EQ(counter.count(), 0) << "n " << n;
  }
  // the counter itself works
  AllocationCounter counter;
  std::unique_ptr<Eigen::MatrixXd> m = std::make_unique<Eigen::MatrixXd>(20, 20);
  EXPECT_GE(counter.count(), 2);
}

}  // namespace
}  // namespace capsim::controller
