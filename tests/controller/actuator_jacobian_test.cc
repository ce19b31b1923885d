// J_A (eq. 16) and J_FA (eq. 21) against central differences through the arm's forward kinematics
// (perturb q, recompute the EPM pose and the wrench on a fixed capsule), for the dipole and the
// exact-point models; the capsule-motion term of eq. (22) against moving the capsule; and the
// allocation-free EPM Jacobian against controller/kinematic_chain.h.
#include <cmath>
#include <random>

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "controller/actuator_jacobian.h"
#include "controller/epm_kinematics_rt.h"
#include "controller_test_util.h"

namespace capsim::controller {
namespace {

using magnetics::WrenchJacobian;
using magnetics::WrenchModel;

// Central differences in q with h = 1e-6 rad. For the pose (|p| ~ 1 m, derivatives O(1)):
// truncation h^2/6 |d3p/dq3| ~ 2e-13, roundoff eps |p| / h ~ 2e-10; 1e-8 m/rad leaves 50x margin.
constexpr double kStep = 1e-6;
constexpr double kPoseTolerance = 1e-8;
// For the wrench, relative to the largest entry of J_FA (~10 N/rad at 0.12 m): the wrench varies on
// the scale |p| ~ 0.1 m, so truncation ~ h^2 (lever/|p|)^2 ~ 1e-11 relative, roundoff
// eps |w| / (h |J_FA|) ~ 1e-10. 1e-6 relative leaves a wide margin and still catches any wrong block
// (which errs at the 1e-1 level).
constexpr double kWrenchRelTolerance = 1e-6;

Eigen::VectorXd UnitQ(int n, int i) { return Eigen::VectorXd::Unit(n, i); }

std::vector<Eigen::VectorXd> SampleConfigurations(const test::NominalPose& nominal) {
  std::vector<Eigen::VectorXd> qs = {nominal.q};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> d(-0.15, 0.15);
  for (int k = 0; k < 5; ++k) {
    Eigen::VectorXd q = nominal.q;
    for (int i = 0; i < q.size(); ++i) q(i) += d(rng);
    qs.push_back(q);
  }
  return qs;
}

TEST(ActuatorJacobian, MatchesCentralDifferenceOfEpmPositionAndDirection) {
  const test::NominalPose nominal = test::MakeNominalPose();
  const KinematicChain& chain = nominal.chain;
  for (const Eigen::VectorXd& q : SampleConfigurations(nominal)) {
    const Eigen::Isometry3d X_WE = CalcEpmPose(chain, q);
    Eigen::MatrixXd J_A(6, 6);
    CalcActuatorJacobian(CalcEpmJacobian(chain, q), X_WE.linear().col(2), J_A);
    for (int i = 0; i < 6; ++i) {
      const Eigen::Isometry3d Xp = CalcEpmPose(chain, q + kStep * UnitQ(6, i));
      const Eigen::Isometry3d Xm = CalcEpmPose(chain, q - kStep * UnitQ(6, i));
      Vector6d fd;
      fd << (Xp.translation() - Xm.translation()) / (2 * kStep),
          (Xp.linear().col(2) - Xm.linear().col(2)) / (2 * kStep);
      EXPECT_LT((J_A.col(i) - fd).cwiseAbs().maxCoeff(), kPoseTolerance) << "joint " << i;
    }
  }
}

TEST(ActuatorJacobian, HasRankFiveBecauseSpinAboutTheMagnetAxisDoesNothing) {
  const test::NominalPose nominal = test::MakeNominalPose();
  Eigen::MatrixXd J_A(6, 6);
  CalcActuatorJacobian(CalcEpmJacobian(nominal.chain, nominal.q), nominal.ma, J_A);
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(J_A).singularValues();
  // the 6th singular value is zero up to roundoff of entries ~1 (eps ~ 2e-16)
  EXPECT_LT(s(5), 1e-12 * s(0));
  EXPECT_GT(s(4), 1e-3 * s(0));  // and the other five are well away from zero at this pose
}

class ForceActuatorJacobianTest : public ::testing::TestWithParam<WrenchModel> {};

TEST_P(ForceActuatorJacobianTest, MatchesCentralDifferenceOfWrenchThroughForwardKinematics) {
  const WrenchModel model = GetParam();
  const test::NominalPose nominal = test::MakeNominalPose();
  const KinematicChain& chain = nominal.chain;
  // also a capsule heading off the field, so every block of J_F takes part
  const Eigen::Vector3d mcs[2] = {nominal.h_c, Eigen::Vector3d(0.8, 0.5, 0.2).normalized()};
  for (const Eigen::Vector3d& mc : mcs) {
    for (const Eigen::VectorXd& q : SampleConfigurations(nominal)) {
      const Eigen::Isometry3d X_WE = CalcEpmPose(chain, q);
      magnetics::Wrench w;
      WrenchJacobian J_F;
      ASSERT_TRUE(magnetics::CalcWrenchAndJacobian(model, magnetics::MagnetPair(),
                                                   nominal.p_c - X_WE.translation(),
                                                   X_WE.linear().col(2), mc, &w, &J_F));
      Eigen::MatrixXd J_A(6, 6), J_FA(6, 6);
      CalcActuatorJacobian(CalcEpmJacobian(chain, q), X_WE.linear().col(2), J_A);
      CalcForceActuatorJacobian(J_F, J_A, J_FA);
      const double scale = J_FA.cwiseAbs().maxCoeff();
      ASSERT_GT(scale, 0.1);  // N/rad: a live coupling, so the relative test means something
      for (int i = 0; i < 6; ++i) {
        const Vector6d fd = (test::WrenchAtJoints(model, chain, q + kStep * UnitQ(6, i),
                                                  nominal.p_c, mc) -
                             test::WrenchAtJoints(model, chain, q - kStep * UnitQ(6, i),
                                                  nominal.p_c, mc)) /
                            (2 * kStep);
        EXPECT_LT((J_FA.col(i) - fd).cwiseAbs().maxCoeff(), kWrenchRelTolerance * scale)
            << magnetics::WrenchModelName(model) << " joint " << i;
      }
      // a finite joint step: w(q + dq) - w(q) = J_FA dq + O(|dq|^2), so the relative remainder is
      // ~ |dq| c lever / |p| with c ~ 5 (the 1/|p|^4 law), lever ~ 0.5 m, |p| = 0.12 m: ~2e-5 at
      // |dq| = 1e-6 rad; roundoff eps |w| / |dw| ~ 1e-10. 2e-4 relative leaves a 10x margin.
      const Eigen::VectorXd dq = 1e-6 * Eigen::VectorXd::LinSpaced(6, -1, 1.5);
      const Vector6d dw = test::WrenchAtJoints(model, chain, q + dq, nominal.p_c, mc) -
                          test::WrenchAtJoints(model, chain, q, nominal.p_c, mc);
      EXPECT_LT((J_FA * dq - dw).norm(), 2e-4 * dw.norm());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, ForceActuatorJacobianTest,
                         ::testing::Values(WrenchModel::kDipole, WrenchModel::kExactPoint),
                         [](const auto& info) {
                           return info.param == WrenchModel::kDipole ? "Dipole" : "ExactPoint";
                         });

// Moving the capsule with velocity v and turning its heading at omega (mc_dot = omega x mc) changes
// the wrench at J_F [v; 0; mc_dot]. Central difference over time h = 1e-6 s with |v| ~ 0.05 m/s:
// the same error budget as above.
TEST(CapsuleMotionWrenchRate, MatchesCentralDifferenceOfMovingCapsule) {
  const test::NominalPose nominal = test::MakeNominalPose();
  const Eigen::Vector3d v(0.03, -0.02, 0.01);
  const Eigen::Vector3d omega(0.1, 0.4, -0.3);
  for (const WrenchModel model : {WrenchModel::kDipole, WrenchModel::kExactPoint}) {
    const Eigen::Vector3d mc = Eigen::Vector3d(0.9, 0.3, 0.1).normalized();
    magnetics::Wrench w;
    WrenchJacobian J_F;
    ASSERT_TRUE(magnetics::CalcWrenchAndJacobian(model, magnetics::MagnetPair(),
                                                 nominal.p_c - nominal.p_a, nominal.ma, mc, &w,
                                                 &J_F));
    const Vector6d rate = CalcCapsuleMotionWrenchRate(J_F, v, omega.cross(mc));
    auto wrench_at = [&](double t) {
      const Eigen::Vector3d mc_t = Eigen::AngleAxisd(omega.norm() * t, omega.normalized()) * mc;
      return test::Stack(magnetics::CalcWrench(model, magnetics::MagnetPair(),
                                               nominal.p_c + v * t - nominal.p_a, nominal.ma, mc_t));
    };
    const Vector6d fd = (wrench_at(kStep) - wrench_at(-kStep)) / (2 * kStep);
    EXPECT_LT((rate - fd).cwiseAbs().maxCoeff(), kWrenchRelTolerance * rate.cwiseAbs().maxCoeff())
        << magnetics::WrenchModelName(model);
  }
}

// CalcEpmJacobian is the in-place form with an allocated result: equal exactly. The pose is
// CalcEpmPose's product grouped another way: equal to roundoff (1e-14 for entries ~1, the order of
// a few hundred flops at eps).
TEST(EpmKinematicsRt, MatchesKinematicChainPoseAndJacobian) {
  KinematicChain chain = test::MakeTestArm();
  chain.X_WA.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  chain.X_WA.rotate(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()));
  std::mt19937_64 rng(3);
  for (int k = 0; k < 50; ++k) {
    Eigen::VectorXd q(6);
    for (int i = 0; i < 6; ++i) {
      q(i) = std::uniform_real_distribution<double>(chain.joints[i].lower, chain.joints[i].upper)(rng);
    }
    Eigen::Isometry3d X_WE;
    Eigen::MatrixXd J_R(6, 6);
    CalcEpmPoseAndJacobianInPlace(chain, q, &X_WE, J_R);
    EXPECT_LT((X_WE.matrix() - CalcEpmPose(chain, q).matrix()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_EQ((J_R - CalcEpmJacobian(chain, q)).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(Skew, IsTheCrossProductMatrix) {
  const Eigen::Vector3d a(0.3, -1.2, 2.0), b(-0.7, 0.4, 1.1);
  EXPECT_LT((Skew(a) * b - a.cross(b)).norm(), 1e-15);
  EXPECT_EQ((Skew(a) + Skew(a).transpose()).norm(), 0.0);  // skew-symmetric exactly
}

}  // namespace
}  // namespace capsim::controller
