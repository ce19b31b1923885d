// SafetyGuard: the speed limit clamps exactly and only beyond its tolerance; a step raising the
// predicted force above the limit is refused, one lowering it is not; the predicted force is the
// magnetics model's at the commanded EPM pose.
#include "hardware/safety_guard.h"

#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "scene/scene_chain.h"
#include "scene/scene_loader.h"

namespace capsim::hardware {
namespace {

struct Fixture {
  sim::Scene scene = sim::LoadScene(std::string(CAPSIM_SOURCE_DIR) + "/scenes/sine.yaml");
  controller::KinematicChain chain = sim::LoadSceneChain(scene);
  magnetics::MagnetPair magnets;
  Fixture() {
    magnets.epm = scene.epm;
    magnets.capsule = scene.capsule.magnet;
  }
  SafetyLimits Limits(double max_force) const {
    SafetyLimits l;
    l.dt = 0.01;
    l.max_joint_speed = Eigen::VectorXd::Constant(chain.dof(), 0.5);
    l.max_force = max_force;
    return l;
  }
};

TEST(SafetyGuard, SpeedLimitClampsOnlyBeyondItsTolerance) {
  Fixture f;
  const SafetyGuard guard(f.chain, f.magnets, magnetics::WrenchModel::kDipole, f.Limits(1e300));
  const Eigen::VectorXd q0 = f.scene.arm.q0;
  const Eigen::Vector3d nan = Eigen::Vector3d::Constant(std::nan(""));
  // exactly at the limit (0.5 rad/s * 0.01 s) plus a few ulps: the loop's own rounding, untouched
  Eigen::VectorXd q = q0;
  q[0] += 0.005 * (1 + 4e-16);
  Eigen::VectorXd q_in = q;
  SafetyResult r = guard.Apply(q0, nan, nan, &q);
  EXPECT_FALSE(r.speed_clamped);
  EXPECT_EQ(0, std::memcmp(q.data(), q_in.data(), sizeof(double) * q.size()));
  // well beyond: clamped to exactly the limit, in the step's direction, other joints unchanged
  q = q0;
  q[2] -= 0.05;
  q[4] += 0.001;
  r = guard.Apply(q0, nan, nan, &q);
  EXPECT_TRUE(r.speed_clamped);
  EXPECT_EQ(r.clamped_joint, 2);
  EXPECT_DOUBLE_EQ(q[2], q0[2] - 0.005);
  EXPECT_DOUBLE_EQ(q[4], q0[4] + 0.001);
  EXPECT_FALSE(r.force_held);  // pose unknown: no force check
}

TEST(SafetyGuard, ForceLimitRefusesRaisingStepsOnly) {
  Fixture f;
  const Eigen::VectorXd q0 = f.scene.arm.q0;
  // the capsule below the EPM at the start pose (scene: 0.1 m below)
  const Eigen::Vector3d p_c(0.2, 0.0, 0.02), h_c(1, 0, 0);
  const SafetyGuard probe(f.chain, f.magnets, magnetics::WrenchModel::kDipole, f.Limits(1e300));
  const double f0 = probe.PredictedForce(q0, p_c, h_c);
  ASSERT_TRUE(std::isfinite(f0));
  ASSERT_GT(f0, 0);
  // the same force from the magnetics model directly
  const Eigen::Isometry3d X_WE = controller::CalcEpmPose(f.chain, q0);
  const magnetics::Wrench w = magnetics::CalcWrench(magnetics::WrenchModel::kDipole, f.magnets,
                                                    p_c - X_WE.translation(), X_WE.linear().col(2), h_c);
  EXPECT_DOUBLE_EQ(f0, w.force.norm());
  // find a joint step that raises the force and one that lowers it
  Eigen::VectorXd up = q0, down = q0;
  for (int i = 0; i < f.chain.dof(); ++i) {
    Eigen::VectorXd a = q0, b = q0;
    a[i] += 0.004, b[i] -= 0.004;
    const double fa = probe.PredictedForce(a, p_c, h_c), fb = probe.PredictedForce(b, p_c, h_c);
    if (std::abs(fa - fb) > 1e-3 * f0) {
      up = fa > fb ? a : b;
      down = fa > fb ? b : a;
      break;
    }
  }
  const double f_up = probe.PredictedForce(up, p_c, h_c), f_down = probe.PredictedForce(down, p_c, h_c);
  ASSERT_GT(f_up, f0);
  ASSERT_LT(f_down, f0);
  // limit between f0 and f_up: raising is refused (targets = previous), lowering passes
  const SafetyGuard guard(f.chain, f.magnets, magnetics::WrenchModel::kDipole,
                          f.Limits(0.5 * (f0 + f_up)));
  Eigen::VectorXd q = up;
  SafetyResult r = guard.Apply(q0, p_c, h_c, &q);
  EXPECT_TRUE(r.force_held);
  EXPECT_EQ(q, q0);
  // already above the limit (limit below f0): a step that lowers the force is still allowed
  const SafetyGuard tight(f.chain, f.magnets, magnetics::WrenchModel::kDipole, f.Limits(0.5 * f_down));
  q = down;
  r = tight.Apply(q0, p_c, h_c, &q);
  EXPECT_FALSE(r.force_held);
  EXPECT_EQ(q, down);
  q = up;
  EXPECT_TRUE(tight.Apply(q0, p_c, h_c, &q).force_held);
}

TEST(SafetyGuard, ValidateNamesTheOption) {
  Fixture f;
  SafetyLimits l = f.Limits(1);
  EXPECT_EQ(SafetyGuard::Validate(f.chain, l), "");
  l.max_joint_speed[3] = 0;
  EXPECT_NE(SafetyGuard::Validate(f.chain, l).find("--max-joint-speed"), std::string::npos);
  l = f.Limits(-1);
  EXPECT_NE(SafetyGuard::Validate(f.chain, l).find("--max-force"), std::string::npos);
}

}  // namespace
}  // namespace capsim::hardware
