// The two additions to the paper's loop (controller/control_loop.h): the normal-force hold on the
// f_z row and the desired-path feed-forward. Each is checked against its defining formula and for
// the effect it exists for, at the paper-like nominal pose (controller_test_util.h).
#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "controller/actuator_jacobian.h"
#include "controller/control_loop.h"
#include "controller_test_util.h"

namespace capsim::controller {
namespace {

using magnetics::WrenchModel;
using ::testing::HasSubstr;

class ControlLoopExtensions : public ::testing::TestWithParam<WrenchModel> {
 protected:
  test::NominalPose nominal_ = test::MakeNominalPose();
};

// k_n = 0 is the paper: the f_z row asks for no change. With k_n > 0 it asks for
// k_n (target - f_z) exactly, and the arm's step moves f_z toward the target (a target 0.5 N
// above and below the present force: the predicted f_z rate has the sign of the difference).
TEST_P(ControlLoopExtensions, NormalForceHoldRegulatesFzTowardTarget) {
  const TrajectorySample here = test::DesiredAt(nominal_.p_c, nominal_.h_c);
  {
    ControlLoop loop(test::LoopParams(GetParam()), nominal_.chain, magnetics::MagnetPair());
    const ControlOutput& out = loop.Step(test::PoseAt(0, nominal_.p_c, nominal_.h_c), nominal_.q, here);
    ASSERT_EQ(out.status, ControlStatus::kOk) << out.message;
    EXPECT_EQ(out.w_dot_des(2), 0.0);
  }
  for (double delta : {0.5, -0.5}) {
    ControlParams p = test::LoopParams(GetParam());
    p.k_n = 2;
    ControlLoop probe(test::LoopParams(GetParam()), nominal_.chain, magnetics::MagnetPair());
    const double f_z = probe.Step(test::PoseAt(0, nominal_.p_c, nominal_.h_c), nominal_.q, here).wrench.force.z();
    p.normal_force_target = f_z + delta;
    ControlLoop loop(p, nominal_.chain, magnetics::MagnetPair());
    const ControlOutput& out = loop.Step(test::PoseAt(0, nominal_.p_c, nominal_.h_c), nominal_.q, here);
    ASSERT_EQ(out.status, ControlStatus::kOk) << out.message;
    // same pose, same model: the formula to rounding (1e-12 of the 1 N/s command)
    EXPECT_NEAR(out.w_dot_des(2), 2 * delta, 1e-12);
    EXPECT_EQ(out.normal_force_target, f_z + delta);
    EXPECT_GT(out.w_dot_pred(2) * delta, 0.0) << "delta " << delta;
  }
}

// NaN target: the force at the first step is held, and a later drift of f_z (the capsule 2 mm
// lower, so the attraction is weaker) is commanded back.
TEST_P(ControlLoopExtensions, NormalForceHoldCapturesFirstForce) {
  ControlParams p = test::LoopParams(GetParam());
  p.k_n = 1;
  ControlLoop loop(p, nominal_.chain, magnetics::MagnetPair());
  const TrajectorySample here = test::DesiredAt(nominal_.p_c, nominal_.h_c);
  const ControlOutput& first = loop.Step(test::PoseAt(0, nominal_.p_c, nominal_.h_c), nominal_.q, here);
  ASSERT_EQ(first.status, ControlStatus::kOk) << first.message;
  const double f0 = first.wrench.force.z();
  EXPECT_EQ(first.normal_force_target, f0);
  EXPECT_NEAR(first.w_dot_des(2), 0.0, 1e-15);
  const Eigen::Vector3d lower = nominal_.p_c - Eigen::Vector3d(0, 0, 0.002);
  const ControlOutput& later = loop.Step(test::PoseAt(0.01, lower, nominal_.h_c), nominal_.q,
                                         test::DesiredAt(lower, nominal_.h_c));
  EXPECT_EQ(later.normal_force_target, f0);
  EXPECT_NEAR(later.w_dot_des(2), f0 - later.wrench.force.z(), 1e-12);
  EXPECT_GT(later.w_dot_des(2) * (f0 - later.wrench.force.z()), 0.0);
}

// Desired-path feed-forward: x_dot = w_dot_des - J_F [p_des_dot; 0; h_des_dot], independent of the
// estimated rates; the estimate source is the paper's and ignores the path rates.
TEST_P(ControlLoopExtensions, FeedForwardSourceSelectsWhichRatesAreFed) {
  TrajectorySample moving = test::DesiredAt(nominal_.p_c, nominal_.h_c);
  moving.p_des_dot = Eigen::Vector3d(0.01, 0.004, 0);
  moving.h_des_dot = Eigen::Vector3d(0, 0.05, 0).cross(nominal_.h_c);
  for (FeedForwardSource source : {FeedForwardSource::kEstimate, FeedForwardSource::kDesired}) {
    ControlParams p = test::LoopParams(GetParam());
    p.feed_forward_source = source;
    ControlLoop loop(p, nominal_.chain, magnetics::MagnetPair());
    const ControlOutput& out = loop.Step(test::PoseAt(0, nominal_.p_c, nominal_.h_c), nominal_.q, moving);
    ASSERT_EQ(out.status, ControlStatus::kOk) << out.message;
    magnetics::MagnetPair magnets;
    magnetics::Wrench w;
    magnetics::WrenchJacobian J_F;
    const Eigen::Isometry3d X_WE = CalcEpmPose(nominal_.chain, nominal_.q);
    ASSERT_TRUE(magnetics::CalcWrenchAndJacobian(GetParam(), magnets,
                                                 nominal_.p_c - X_WE.translation(),
                                                 X_WE.linear().col(2), nominal_.h_c, &w, &J_F));
    // first step: the filter's rate estimates are zero, so the estimate source feeds nothing
    const Vector6d fed = source == FeedForwardSource::kDesired
                             ? CalcCapsuleMotionWrenchRate(J_F, moving.p_des_dot, moving.h_des_dot)
                             : Vector6d::Zero();
    EXPECT_LT((out.x_dot - (out.w_dot_des - fed)).norm(), 1e-12 * (1 + fed.norm()));
    if (source == FeedForwardSource::kDesired) {
      EXPECT_GT(fed.norm(), 0.0);
    }
  }
  FeedForwardSource parsed;
  EXPECT_TRUE(ParseFeedForwardSource("desired", &parsed));
  EXPECT_EQ(parsed, FeedForwardSource::kDesired);
  EXPECT_FALSE(ParseFeedForwardSource("path", &parsed));
}

// Torque hold: with the capsule 1 cm along its heading from below the EPM the field there has a
// vertical part and the torque a horizontal (pitch) one. k_t = 0 (the paper) commands nothing for
// it at zero heading error; k_t > 0 commands -k_t tau_xy exactly, and the step reduces it.
TEST_P(ControlLoopExtensions, TorqueHoldDrivesHorizontalTorqueToZero) {
  const Eigen::Vector3d p_c = nominal_.p_c + 0.01 * nominal_.h_c;
  const TrajectorySample here = test::DesiredAt(p_c, nominal_.h_c);
  ControlParams p = test::LoopParams(GetParam());
  p.k_t = 3;
  ControlLoop loop(p, nominal_.chain, magnetics::MagnetPair());
  const ControlOutput& out = loop.Step(test::PoseAt(0, p_c, nominal_.h_c), nominal_.q, here);
  ASSERT_EQ(out.status, ControlStatus::kOk) << out.message;
  const Eigen::Vector2d tau_xy = out.wrench.torque.head<2>();
  ASSERT_GT(tau_xy.norm(), 1e-3);  // N m: a real pitch torque to hold (about 0.025 N m)
  EXPECT_LT((out.w_dot_des.segment<2>(3) - (p.k_o * out.e_o.head<2>() - 3 * tau_xy)).norm(),
            1e-12);
  EXPECT_LT(out.w_dot_pred.segment<2>(3).dot(tau_xy), 0.0);
  ControlParams bad = p;
  bad.k_t = -1;
  EXPECT_THAT(ValidateControlParams(bad, nominal_.chain, magnetics::MagnetPair()),
              HasSubstr("control.k_t"));
}

// Height floor: asked for 5 N more attraction (the EPM must come down), the loop lands the EPM on a
// floor set halfway down its unconstrained step instead of passing it (the floor is met to first
// order: the joint step is ~1e-2 rad, so the remainder is ~1e-2 of the step; bound 2 %), and does
// nothing with a floor below the step.
TEST_P(ControlLoopExtensions, EpmHeightFloorStopsTheDescent) {
  const TrajectorySample here = test::DesiredAt(nominal_.p_c, nominal_.h_c);
  const double z0 = CalcEpmPose(nominal_.chain, nominal_.q).translation().z();
  ControlParams p = test::LoopParams(GetParam());
  p.k_n = 50;
  ControlLoop probe(p, nominal_.chain, magnetics::MagnetPair());
  const ControlOutput& free_step = probe.Step(test::PoseAt(0, nominal_.p_c, nominal_.h_c), nominal_.q, here);
  p.normal_force_target = free_step.wrench.force.z() + 5;
  ControlLoop unconstrained(p, nominal_.chain, magnetics::MagnetPair());
  const double z_free = CalcEpmPose(nominal_.chain,
                                    unconstrained.Step(test::PoseAt(0, nominal_.p_c, nominal_.h_c),
                                                       nominal_.q, here).q_cmd).translation().z();
  ASSERT_LT(z_free, z0 - 1e-6);  // it does come down
  for (double floor : {0.5 * (z0 + z_free), z_free - 1e-3}) {
    p.min_epm_height = floor;
    ControlLoop loop(p, nominal_.chain, magnetics::MagnetPair());
    const ControlOutput& out = loop.Step(test::PoseAt(0, nominal_.p_c, nominal_.h_c), nominal_.q, here);
    const double z1 = CalcEpmPose(nominal_.chain, out.q_cmd).translation().z();
    if (floor > z_free) {
      EXPECT_TRUE(out.height_limited);
      EXPECT_NEAR(z1, floor, 0.02 * (z0 - z_free));
    } else {
      EXPECT_FALSE(out.height_limited);
      EXPECT_EQ(z1, z_free);
    }
  }
  ControlParams bad = test::LoopParams(GetParam());
  bad.min_epm_height = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(ValidateControlParams(bad, nominal_.chain, magnetics::MagnetPair()),
              HasSubstr("control.min_epm_height"));
}

INSTANTIATE_TEST_SUITE_P(BothModels, ControlLoopExtensions,
                         ::testing::Values(WrenchModel::kDipole, WrenchModel::kExactPoint));

TEST(ControlLoopExtensionsValidation, RejectsBadNormalForceParameters) {
  const KinematicChain chain = test::MakeTestArm();
  ControlParams p = test::LoopParams(WrenchModel::kDipole);
  p.k_n = -1;
  EXPECT_THAT(ValidateControlParams(p, chain, magnetics::MagnetPair()), HasSubstr("control.k_n"));
  p.k_n = 1;
  p.normal_force_target = std::numeric_limits<double>::infinity();
  EXPECT_THAT(ValidateControlParams(p, chain, magnetics::MagnetPair()),
              HasSubstr("control.normal_force_target"));
  p.normal_force_target = 2.5;
  EXPECT_EQ(ValidateControlParams(p, chain, magnetics::MagnetPair()), "");
}

}  // namespace
}  // namespace capsim::controller
