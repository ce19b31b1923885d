// Kinematics of the RV-6SDL built from docs/robot.md's DH table (Eigen only; the URDF is checked
// against the same table in tests/scene/chain_loader_test.cc): FK against the plain DH product, the
// Jacobian against central differences, frame round trips, docs/robot.md's wrist-centre figures,
// and IK.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "controller/dh_table.h"
#include "controller/inverse_kinematics.h"
#include "controller/kinematic_chain.h"
#include "tests/controller/controller_test_util.h"

namespace capsim::controller {
namespace {

// FK is a product of ~12 rigid transforms of size ~1 m: double roundoff ~1e-15 m; 1e-9 (the
// required accuracy) leaves six orders of margin for any regrouping error, which would show at the
// ~0.1 m level.
constexpr double kFkTolerance = 1e-9;  // m and rad
constexpr int kSamples = 1000;

using test::AngleBetween;
using test::RandomQ;

// The wrist centre is where axes 4, 5, 6 meet: the origin of DH frame 4 = link 5's frame.
Eigen::Vector3d WristCentre(const KinematicChain& chain, const Eigen::VectorXd& q) {
  return CalcLinkPoses(chain, q)[4].translation();
}

Eigen::Isometry3d SomeBasePose() {
  Eigen::Isometry3d X_WA = Eigen::Isometry3d::Identity();
  X_WA.translation() = Eigen::Vector3d(0.3, -0.2, 0.05);
  X_WA.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  return X_WA;
}

TEST(Kinematics, ChainFromDhMatchesPlainDhProductAtRandomConfigurations) {
  const std::vector<DhRow> dh = Rv6sdlDhTable();
  const KinematicChain chain = MakeChainFromDh(dh);
  std::mt19937_64 rng(1);
  double worst_p = 0, worst_r = 0;
  for (int s = 0; s < kSamples; ++s) {
    const Eigen::VectorXd q = RandomQ(chain, rng);
    const std::vector<Eigen::Isometry3d> X_AF = CalcDhFramePoses(dh, q);
    const Eigen::Isometry3d X_AT = CalcFlangePose(chain, q);
    worst_p = std::max(worst_p, (X_AT.translation() - X_AF[5].translation()).norm());
    worst_r = std::max(worst_r, AngleBetween(X_AT.linear(), X_AF[5].linear()));
    // link i = DH frame i-1 turned by q_i + offset_i about its z
    const std::vector<Eigen::Isometry3d> X_AL = CalcLinkPoses(chain, q);
    for (int i = 0; i < 6; ++i) {
      Eigen::Isometry3d X_AFprev = i == 0 ? Eigen::Isometry3d::Identity() : X_AF[i - 1];
      const Eigen::Isometry3d expected =
          X_AFprev * Eigen::AngleAxisd(q[i] + dh[i].theta_offset, Eigen::Vector3d::UnitZ());
      worst_p = std::max(worst_p, (X_AL[i].translation() - expected.translation()).norm());
      worst_r = std::max(worst_r, AngleBetween(X_AL[i].linear(), expected.linear()));
    }
  }
  EXPECT_LT(worst_p, kFkTolerance);
  EXPECT_LT(worst_r, kFkTolerance);
}

TEST(Kinematics, FramesComposeAndRoundTrip) {
  KinematicChain chain = MakeChainFromDh(Rv6sdlDhTable(), DefaultEpmMount());
  chain.X_WA = SomeBasePose();
  std::mt19937_64 rng(2);
  for (int s = 0; s < 100; ++s) {
    const Eigen::VectorXd q = RandomQ(chain, rng);
    const Eigen::Isometry3d X_WT = CalcFlangePose(chain, q);
    const Eigen::Isometry3d X_WE = CalcEpmPose(chain, q);
    const Eigen::Isometry3d X_WLn = CalcLinkPoses(chain, q).back();
    // roundoff of a few products of unit-size transforms: 1e-14 is ~50 eps
    EXPECT_TRUE((X_WT.inverse() * X_WE).isApprox(chain.X_TE, 1e-12));
    EXPECT_TRUE((X_WLn.inverse() * X_WT).isApprox(chain.X_LnT, 1e-12));
    EXPECT_TRUE((X_WE * X_WE.inverse()).isApprox(Eigen::Isometry3d::Identity(), 1e-14));
    // moving the base moves everything rigidly
    KinematicChain at_origin = chain;
    at_origin.X_WA = Eigen::Isometry3d::Identity();
    EXPECT_TRUE((chain.X_WA * CalcEpmPose(at_origin, q)).isApprox(X_WE, 1e-12));
  }
}

// FK at 0 would hide a missing theta offset: the zero pose has the forearm vertical
// (docs/robot.md).
// The figures are quoted to 1 mm, so they are checked to half a millimetre; the exact values are
// sums of link lengths (a1 - a3, 0, d1 + a2 + d4), checked to roundoff.
TEST(Kinematics, WristCentreAtZeroMatchesRobotMd) {
  const std::vector<DhRow> dh = Rv6sdlDhTable();
  const KinematicChain chain = MakeChainFromDh(dh);
  const Eigen::Vector3d p = WristCentre(chain, Eigen::VectorXd::Zero(6));
  EXPECT_NEAR(p.x(), -0.015, 5e-4);
  EXPECT_NEAR(p.y(), 0.0, 5e-4);
  EXPECT_NEAR(p.z(), 1.155, 5e-4);
  EXPECT_TRUE(
      p.isApprox(Eigen::Vector3d(dh[0].a - dh[2].a, 0, dh[0].d + dh[1].a + dh[3].d), 1e-14));
}

double HorizontalReach(const KinematicChain& chain, const Eigen::VectorXd& q) {
  return WristCentre(chain, q).head<2>().norm();
}

// Largest horizontal distance of the wrist centre from the base axis over the joint box: grid
// search over all joints that move the wrist centre, then a bound-constrained pattern search from
// the best grid points. Which joints matter is itself checked (q1 turns about the base axis; q4..q6
// turn about axes through the wrist centre), so the search is over q2, q3 with the others at random
// values.
TEST(Kinematics, LargestHorizontalWristReachWithinLimitsIs0p9016) {
  const KinematicChain chain = MakeChainFromDh(Rv6sdlDhTable());
  std::mt19937_64 rng(3);
  const Eigen::VectorXd q_other = RandomQ(chain, rng);
  for (int s = 0; s < 100; ++s) {
    Eigen::VectorXd q = RandomQ(chain, rng), q_moved = q;
    q_moved[0] = q_other[0];
    q_moved.tail<3>() = q_other.tail<3>();
    EXPECT_NEAR(HorizontalReach(chain, q), HorizontalReach(chain, q_moved), 1e-12);
  }
  const RevoluteJoint& j2 = chain.joints[1];
  const RevoluteJoint& j3 = chain.joints[2];
  auto reach = [&](double q2, double q3) {
    Eigen::VectorXd q = q_other;
    q[1] = std::min(std::max(q2, j2.lower), j2.upper);
    q[2] = std::min(std::max(q3, j3.lower), j3.upper);
    return HorizontalReach(chain, q);
  };
  constexpr int kGrid = 100;
  std::vector<std::pair<double, Eigen::Vector2d>> grid;
  for (int a = 0; a <= kGrid; ++a) {
    for (int b = 0; b <= kGrid; ++b) {
      const double q2 = j2.lower + (j2.upper - j2.lower) * a / kGrid;
      const double q3 = j3.lower + (j3.upper - j3.lower) * b / kGrid;
      grid.push_back({reach(q2, q3), Eigen::Vector2d(q2, q3)});
    }
  }
  std::sort(grid.begin(), grid.end(),
            [](const auto& x, const auto& y) { return x.first > y.first; });
  double best = 0;
  for (int start = 0; start < 5; ++start) {  // the reach has two mirror-image maxima (front, back)
    Eigen::Vector2d x = grid[start].second;
    double f = grid[start].first;
    for (double step = 0.05; step > 1e-10; step *= 0.5) {
      for (bool improved = true; improved;) {
        improved = false;
        for (const Eigen::Vector2d& d : {Eigen::Vector2d(step, 0), Eigen::Vector2d(-step, 0),
                                         Eigen::Vector2d(0, step), Eigen::Vector2d(0, -step)}) {
          const Eigen::Vector2d y(std::min(std::max(x[0] + d[0], j2.lower), j2.upper),
                                  std::min(std::max(x[1] + d[1], j3.lower), j3.upper));
          if (reach(y[0], y[1]) > f) {
            x = y;
            f = reach(y[0], y[1]);
            improved = true;
          }
        }
      }
    }
    best = std::max(best, f);
  }
  // docs/robot.md quotes 0.9016 m: half a unit in its last digit
  EXPECT_NEAR(best, 0.9016, 5e-5);
}

// Central differences with h = 1e-6 rad on positions of size ~1 m: truncation h^2 |p'''| / 6 ~
// 2e-13, roundoff eps |p| / h ~ 2e-10 m/rad. The angular part is log(R(q+h) R(q-h)^T) / 2h, with
// the same error budget. 1e-8 m/rad and rad/rad leave a 50x margin; the entries are ~0.1..1.
constexpr double kFdStep = 1e-6;  // rad
constexpr double kJacobianTolerance = 1e-8;

TEST(Kinematics, EpmJacobianMatchesCentralDifferencesOfFk) {
  KinematicChain chain = MakeChainFromDh(Rv6sdlDhTable(), DefaultEpmMount());
  chain.X_WA = SomeBasePose();
  std::mt19937_64 rng(4);
  for (int s = 0; s < 200; ++s) {
    const Eigen::VectorXd q = RandomQ(chain, rng);
    const Eigen::MatrixXd J = CalcEpmJacobian(chain, q);
    ASSERT_EQ(J.rows(), 6);
    ASSERT_EQ(J.cols(), 6);
    for (int k = 0; k < 6; ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp[k] += kFdStep;
      qm[k] -= kFdStep;
      const Eigen::Isometry3d Xp = CalcEpmPose(chain, qp), Xm = CalcEpmPose(chain, qm);
      const Eigen::Vector3d v = (Xp.translation() - Xm.translation()) / (2 * kFdStep);
      const Eigen::AngleAxisd dR(Xp.linear() * Xm.linear().transpose());
      const Eigen::Vector3d w = dR.angle() * dR.axis() / (2 * kFdStep);
      EXPECT_LT((J.block<3, 1>(0, k) - v).norm(), kJacobianTolerance) << "joint " << k;
      EXPECT_LT((J.block<3, 1>(3, k) - w).norm(), kJacobianTolerance) << "joint " << k;
    }
  }
}

// A mount with the EPM centre far off the flange axis makes the linear part differ from the
// flange's by omega x p_TE: the Jacobian is of the EPM centre, not of the flange.
TEST(Kinematics, EpmJacobianIsOfTheEpmCentreNotTheFlange) {
  KinematicChain chain = MakeChainFromDh(Rv6sdlDhTable());
  chain.X_TE.translation() = Eigen::Vector3d(0.2, -0.1, 0.15);
  const Eigen::VectorXd q = (Eigen::VectorXd(6) << 0.3, 0.2, -0.4, 0.5, 0.6, -0.7).finished();
  const Eigen::MatrixXd J = CalcEpmJacobian(chain, q);
  KinematicChain flange_only = chain;
  flange_only.X_TE = Eigen::Isometry3d::Identity();
  const Eigen::MatrixXd J_T = CalcEpmJacobian(flange_only, q);
  const Eigen::Vector3d p_ToEo_W =
      CalcEpmPose(chain, q).translation() - CalcFlangePose(chain, q).translation();
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d w = J.block<3, 1>(3, k);
    EXPECT_TRUE(w.isApprox(J_T.block<3, 1>(3, k), 1e-14));
    EXPECT_LT((J.block<3, 1>(0, k) - (J_T.block<3, 1>(0, k) + w.cross(p_ToEo_W))).norm(), 1e-14);
  }
}

// ---------------------------------------------------------------------------------------- IK
KinematicChain ArmWithEpm() { return MakeChainFromDh(Rv6sdlDhTable(), DefaultEpmMount()); }

void ExpectWithinLimits(const KinematicChain& chain, const Eigen::VectorXd& q) {
  for (int i = 0; i < chain.dof(); ++i) {
    EXPECT_GE(q[i], chain.joints[i].lower);
    EXPECT_LE(q[i], chain.joints[i].upper);
  }
}

// Targets are FK of random joint vectors, so they are reachable within the limits; seeds are
// independent random joint vectors. One start from a random seed can end in a local minimum against
// a joint limit, so the claim is: every target converges with the solver's deterministic restarts
// (the default), and most without. Measured on 1000 targets: 65% from one start, 93% with the
// limits removed (so the limits make the local minima), all with <= 10 starts; 55% here is 3
// standard deviations below 65%.
TEST(InverseKinematics, FiveDofConvergesFromRandomSeedsToRandomReachableTargets) {
  const KinematicChain chain = ArmWithEpm();
  std::mt19937_64 rng(5);
  IkOptions single;
  single.restarts = 0;
  const IkOptions multi;
  constexpr int kTargets = 200;
  int single_ok = 0;
  for (int s = 0; s < kTargets; ++s) {
    const Eigen::Isometry3d X_WE = CalcEpmPose(chain, RandomQ(chain, rng));
    const EpmTarget target{X_WE.translation(), X_WE.linear().col(2)};
    const Eigen::VectorXd seed = RandomQ(chain, rng);
    if (SolveEpmIk(chain, target, seed, single).status == IkStatus::kConverged) ++single_ok;
    const IkResult r = SolveEpmIk(chain, target, seed, multi);
    ASSERT_EQ(r.status, IkStatus::kConverged) << "target " << s << ": " << r.message;
    ExpectWithinLimits(chain, r.q);
    // the reported errors are recomputed here from FK, independently of the solver
    const Eigen::Isometry3d X = CalcEpmPose(chain, r.q);
    EXPECT_LT((X.translation() - target.p_WEo).norm(), multi.position_tolerance);
    EXPECT_LT(std::acos(std::min(1.0, X.linear().col(2).dot(target.ez_W))),
              1e-7);  // acos loses half the digits
    EXPECT_LE(r.position_error, multi.position_tolerance);
    EXPECT_LE(r.angle_error, multi.angle_tolerance);
  }
  EXPECT_GE(single_ok, kTargets * 55 / 100) << single_ok << " of " << kTargets << " from one start";
}

TEST(InverseKinematics, FullPoseConvergesToRandomReachablePoses) {
  const KinematicChain chain = ArmWithEpm();
  std::mt19937_64 rng(6);
  const IkOptions options;
  for (int s = 0; s < 100; ++s) {
    const Eigen::Isometry3d X_WE = CalcEpmPose(chain, RandomQ(chain, rng));
    EpmTarget target;
    target.p_WEo = X_WE.translation();
    target.full_pose = true;
    target.R_WE = X_WE.linear();
    const IkResult r = SolveEpmIk(chain, target, RandomQ(chain, rng), options);
    ASSERT_EQ(r.status, IkStatus::kConverged) << "target " << s << ": " << r.message;
    ExpectWithinLimits(chain, r.q);
    const Eigen::Isometry3d X = CalcEpmPose(chain, r.q);
    EXPECT_LT((X.translation() - target.p_WEo).norm(), options.position_tolerance);
    EXPECT_LT(AngleBetween(X.linear(), target.R_WE), 1e-8);
  }
}

// The seed being the answer must return it untouched, in zero iterations.
TEST(InverseKinematics, SeedAtTheSolutionReturnsItImmediately) {
  const KinematicChain chain = ArmWithEpm();
  const Eigen::VectorXd q = (Eigen::VectorXd(6) << 0.1, 0.4, 0.9, -0.2, 0.7, 0.3).finished();
  const Eigen::Isometry3d X_WE = CalcEpmPose(chain, q);
  const IkResult r = SolveEpmIk(chain, {X_WE.translation(), X_WE.linear().col(2)}, q);
  EXPECT_EQ(r.status, IkStatus::kConverged);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_TRUE(r.q.isApprox(q, 0));
}

// 3 m from the base is beyond reach (0.9016 m wrist reach + 0.17 m to the EPM centre): the solver
// must say so, stay within the limits and end pointing at the target, as close as the arm gets.
TEST(InverseKinematics, UnreachableTargetIsReportedNotConverged) {
  const KinematicChain chain = ArmWithEpm();
  const EpmTarget target{Eigen::Vector3d(3.0, 0.0, 0.4), Eigen::Vector3d::UnitX()};
  IkOptions options;
  options.restarts = 2;
  const IkResult r = SolveEpmIk(chain, target, Eigen::VectorXd::Zero(6), options);
  EXPECT_NE(r.status, IkStatus::kConverged);
  EXPECT_NE(r.status, IkStatus::kInvalidInput);
  EXPECT_FALSE(r.message.empty());
  ExpectWithinLimits(chain, r.q);
  EXPECT_GT(r.position_error, 3.0 - 1.2);
  EXPECT_LT(r.position_error, 3.0 - 0.8);
}

TEST(InverseKinematics, RejectsBadInputNamingIt) {
  const KinematicChain chain = ArmWithEpm();
  const EpmTarget good{Eigen::Vector3d(0.5, 0, 0.5), Eigen::Vector3d::UnitX()};
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(6);
  auto expect_invalid = [&](const IkResult& r, const std::string& needle) {
    EXPECT_EQ(r.status, IkStatus::kInvalidInput);
    EXPECT_NE(r.message.find(needle), std::string::npos) << r.message;
  };
  expect_invalid(SolveEpmIk(chain, good, Eigen::VectorXd::Zero(5)),
                 "seed has 5 joint angles, expected 6");
  expect_invalid(SolveEpmIk(chain, {Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d::UnitX()}, q0),
                 "target position");
  expect_invalid(SolveEpmIk(chain, {good.p_WEo, Eigen::Vector3d::Zero()}, q0), "ez_W");
  EpmTarget skewed = good;
  skewed.full_pose = true;
  skewed.R_WE = 2 * Eigen::Matrix3d::Identity();
  expect_invalid(SolveEpmIk(chain, skewed, q0), "R_WE");
  IkOptions bad;
  bad.max_step = 0;
  expect_invalid(SolveEpmIk(chain, good, q0, bad), "max_step");
  KinematicChain flipped = chain;
  std::swap(flipped.joints[2].lower, flipped.joints[2].upper);
  expect_invalid(SolveEpmIk(flipped, good, q0), "joint 'joint3'");
}

}  // namespace
}  // namespace capsim::controller
