// ControlNode in the sensors mode: with ideal sensors it drives the arm as the pose mode does with
// the true pose; on every degenerate sample (NaN, saturated triplet, weak field, singular plane)
// it holds the arm (q_cmd unchanged, q_dot = 0) and reports the estimator's status.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "controller/control_node.h"
#include "controller/kinematic_chain.h"
#include "tests/controller/controller_test_util.h"
#include "tests/controller/estimator_test_util.h"

namespace capsim::controller {
namespace {

constexpr double kDt = 0.01;

struct Fixture {
  test::NominalPose nominal = test::MakeNominalPose(0.1);
  CapsuleEstimatorParams est = test::MakeEstimatorParams(LocalizationMethod::kDipoleInversion);
  Eigen::Matrix3d R_WC = test::CapsuleOrientation(0.0);
  Eigen::Isometry3d X_WE;

  Fixture() {
    est.localization.field_noise = 1e-4;  // T: realistic, sets the observability test
    X_WE = CalcEpmPose(nominal.chain, nominal.q);
  }
  std::unique_ptr<ControlNode> MakeNode(bool with_estimator) {
    LineParams line;
    line.start = nominal.p_c;
    line.direction = Eigen::Vector3d::UnitX();
    line.length = 0.1;
    line.speed = 0.01;
    line.start_time = 0.0;
    std::string why;
    auto trajectory = MakeLineTrajectory(line, &why);
    EXPECT_TRUE(trajectory) << why;
    magnetics::MagnetPair magnets;
    if (!with_estimator) {
      return std::make_unique<ControlNode>(test::LoopParams(), nominal.chain, magnets,
                                           std::move(trajectory));
    }
    return std::make_unique<ControlNode>(test::LoopParams(), nominal.chain, magnets,
                                         std::move(trajectory), est);
  }
  CapsuleMessage Sensors(double t) const {
    CapsuleMessage m;
    m.kind = CapsuleMessage::Kind::kSensors;
    m.sensors = test::SynthesizeFrame(est, t, nominal.p_c, R_WC, X_WE);
    return m;
  }
  CapsuleMessage Pose(double t) const {
    CapsuleMessage m;
    m.pose.time = t;
    m.pose.p_c = nominal.p_c;
    m.pose.h_c = R_WC.col(2);
    return m;
  }
};

// Ideal sensors locate the capsule to ~1e-12 m and the heading to ~1e-9 rad, so both nodes command
// the same joints to ~1e-9 rad over 30 ticks (the loop's response to a pose difference d is
// ~k_p d dt / |J_FA| per tick, far below that).
TEST(ControlNode, SensorsModeWithIdealSensorsMatchesThePoseMode) {
  Fixture f;
  auto sensors = f.MakeNode(true);
  auto pose = f.MakeNode(false);
  ASSERT_TRUE(sensors->ok()) << sensors->error();
  for (int i = 0; i < 30; ++i) {
    const ControlOutput& a = sensors->Step(f.Sensors(i * kDt), f.nominal.q);
    ASSERT_EQ(sensors->estimate()->status, EstimatorStatus::kOk) << sensors->estimate()->message;
    const Eigen::VectorXd q_a = a.q_cmd;
    const ControlOutput& b = pose->Step(f.Pose(i * kDt), f.nominal.q);
    EXPECT_EQ(a.status, b.status);
    EXPECT_LT((q_a - b.q_cmd).cwiseAbs().maxCoeff(), 1e-9) << "tick " << i;
  }
}

TEST(ControlNode, SensorsModeWithoutAnEstimatorHolds) {
  Fixture f;
  auto node = f.MakeNode(false);
  const ControlOutput& out = node->Step(f.Sensors(0), f.nominal.q);
  EXPECT_EQ(out.status, ControlStatus::kInvalidInput);
  EXPECT_EQ(out.q_cmd, f.nominal.q);
  EXPECT_EQ(node->estimate(), nullptr);
}

// After 20 good ticks the arm is moving (the path asks for motion); each bad sample must hold it
// exactly where it was commanded and say why, and the next good sample resumes control.
TEST(ControlNode, HoldsTheArmOnEveryDegenerateSample) {
  struct Case {
    const char* name;
    EstimatorStatus expected;
    void (*spoil)(const Fixture&, CapsuleMessage*);
  };
  const Case cases[] = {
      {"nan", EstimatorStatus::kInvalidSample,
       [](const Fixture&, CapsuleMessage* m) {
         m->sensors.B_Hk[1].z() = std::numeric_limits<double>::quiet_NaN();
       }},
      {"saturated", EstimatorStatus::kSaturated,
       [](const Fixture&, CapsuleMessage* m) { m->sensors.hall_saturated[0] = true; }},
      {"weak field", EstimatorStatus::kWeakField,
       [](const Fixture& f, CapsuleMessage* m) {
         // the EPM 1 m away: only the capsule's own field is left after the residual is removed
         Eigen::Isometry3d far = f.X_WE;
         far.translation().z() += 1.0;
         m->sensors = test::SynthesizeFrame(f.est, m->sensors.time, f.nominal.p_c, f.R_WC, far);
       }},
      {"singular plane", EstimatorStatus::kSingularPlane,
       [](const Fixture& f, CapsuleMessage* m) {
         // both triplets in the EPM's mid-plane, straight below its axis (estimator_test.cc)
         Eigen::Matrix3d R;
         R.col(0) = Eigen::Vector3d(0, 0.6, -0.8);
         R.col(1) = Eigen::Vector3d(1, 0, 0);
         R.col(2) = Eigen::Vector3d(0, -0.8, -0.6);
         m->sensors = test::SynthesizeFrame(f.est, m->sensors.time, f.nominal.p_c, R, f.X_WE);
       }},
  };
  for (const Case& c : cases) {
    Fixture f;
    auto node = f.MakeNode(true);
    ASSERT_TRUE(node->ok()) << node->error();
    Eigen::VectorXd q_cmd;
    int i = 0;
    for (; i < 20; ++i) q_cmd = node->Step(f.Sensors(i * kDt), f.nominal.q).q_cmd;
    ASSERT_GT((q_cmd - f.nominal.q).norm(), 0) << c.name << ": the arm should be moving";
    for (int bad = 0; bad < 3; ++bad, ++i) {
      CapsuleMessage m = f.Sensors(i * kDt);
      c.spoil(f, &m);
      const ControlOutput& out = node->Step(m, f.nominal.q);
      EXPECT_EQ(node->estimate()->status, c.expected) << c.name;
      EXPECT_EQ(out.status, ControlStatus::kInvalidInput) << c.name;
      EXPECT_STREQ(out.message, node->estimate()->message) << c.name;
      EXPECT_EQ(out.q_cmd, q_cmd) << c.name << ": the arm must hold";
      EXPECT_EQ(out.q_dot, Eigen::VectorXd::Zero(6)) << c.name;
    }
    const ControlOutput& resumed = node->Step(f.Sensors(i * kDt), f.nominal.q);
    EXPECT_EQ(node->estimate()->status, EstimatorStatus::kOk) << c.name;
    EXPECT_NE(resumed.status, ControlStatus::kInvalidInput) << c.name;
  }
}

TEST(ControlNode, RejectsInvalidEstimatorParameters) {
  Fixture f;
  f.est.max_yaw_std = 0;
  auto node = f.MakeNode(true);
  EXPECT_FALSE(node->ok());
  EXPECT_NE(node->error().find("max_yaw_std"), std::string::npos) << node->error();
  const ControlOutput& out = node->Step(f.Sensors(0), f.nominal.q);
  EXPECT_NE(out.status, ControlStatus::kOk);
  EXPECT_EQ(out.q_dot, Eigen::VectorXd::Zero(6));
}

}  // namespace
}  // namespace capsim::controller
