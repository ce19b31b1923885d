// Tether statics against Euler-Bernoulli beam theory: a horizontal clamped tether, small deflection.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "tests/tether/bare_world.h"
#include "tether/tether_builder.h"
#include "tether/tether_params.h"

namespace capsim::tether {
namespace {

constexpr double kG = 9.81;  // m/s^2
constexpr double kDt = 1e-3;  // s

// A stiff tether (EI = 4 N m^2) so that the deflection is 1e-3 of the length: the geometric
// nonlinearity of the chain is then O((delta/L)^2) ~ 1e-6, far below the tolerances. Damping is
// set to a damping time EI/damping ~ 5 ms, so every mode (stiffness-proportional damping) has
// decayed by 1e-8 well before 1.5 s.
TetherParams StiffTether(int links) {
  TetherParams p;
  p.links = links;
  p.length = 0.4;
  p.diameter = 0.004;
  p.mass = 0.02;
  p.bending_stiffness = 4.0;
  p.torsional_stiffness = 4.0;
  p.damping = 0.02;
  return p;
}

Eigen::Vector3d TipPosition(const TetherBody& t) {
  const int last = t.TetherLinkIndex(t.links() - 1);
  const Eigen::Isometry3d X = t.LinkPose(last);
  return X * Eigen::Vector3d(0.5 * t.discretization().link_length, 0, 0);
}

// Settles the clamped tether (root at the origin, along +x) and returns the tip's sag (m, > 0 down).
double SettledTipSag(const TetherParams& p, double gravity, double tip_load, SpringMode mode,
                     int iterations) {
  testing::BareWorld bare(btVector3(0, 0, -gravity), iterations);
  TetherBuildOptions options;
  options.spring_mode = mode;
  std::string error;
  auto tether = BuildTether(p, nullptr, Eigen::Isometry3d::Identity(), options, &error);
  EXPECT_TRUE(tether) << error;
  EXPECT_TRUE(tether->AddToWorld(bare.world.get()));
  btMultiBody* mb = tether->multibody();
  const int last = tether->TetherLinkIndex(p.links - 1);
  for (int step = 0; step < 1500; ++step) {
    if (tip_load != 0) {
      // the load acts at the tip: force at the COM plus the moment of its offset.
      tether->RefreshKinematics();
      const Eigen::Isometry3d X = tether->LinkPose(last);
      const Eigen::Vector3d f(0, 0, -tip_load);
      const Eigen::Vector3d r = X.linear() * Eigen::Vector3d(0.5 * tether->discretization().link_length, 0, 0);
      mb->addLinkForce(last, btVector3(f.x(), f.y(), f.z()));
      const Eigen::Vector3d t = r.cross(f);
      mb->addLinkTorque(last, btVector3(t.x(), t.y(), t.z()));
    }
    tether->springs()->ApplyExplicitTorques();
    bare.Step(kDt);
    tether->RefreshKinematics();
  }
  return -TipPosition(*tether).z();
}

// Trapezoid-rule discretization error (tether_params.h): tip load 1 + 1/(2N^2), own weight 1 + 1/N^2.
double TipLoadRatio(int n) { return 1 + 1.0 / (2.0 * n * n); }
double OwnWeightRatio(int n) { return 1 + 1.0 / (1.0 * n * n); }

// The bound against beam theory is 2 %; the chain must also match its own predicted
// discretization error to 0.1 % (what remains: O((delta/L)^2) nonlinearity and solver residue).
constexpr double kBeamTolerance = 0.02;
constexpr double kDiscreteTolerance = 1e-3;

// Solver iterations per step. The default implicit springs (backward Euler in the articulated-body
// pass, joint_springs.h) need none: the statics are exact after one solve per step, at any
// stiffness and chain length. (The constraint-row springs need 500 Gauss-Seidel
// iterations at N = 10 and are unstable at N = 40 even with 500: 120 nearly hard rows along a
// chain. SpringModes.ArticulatedAndRowSpringsAgreeAtTenLinks below keeps them comparable.)
constexpr int kIterations = 10;

class Cantilever : public ::testing::TestWithParam<int> {};

TEST_P(Cantilever, TipDeflectionUnderTipLoadMatchesEulerBernoulli) {
  const int n = GetParam();
  const TetherParams p = StiffTether(n);
  const double load = 3 * p.bending_stiffness * 4e-4 / std::pow(p.length, 3);  // delta = 0.4 mm
  const double beam = CantileverTipDeflectionUnderTipLoad(load, p.length, p.bending_stiffness);
  const double sag = SettledTipSag(p, 0.0, load, SpringMode::kImplicit, kIterations);
  EXPECT_NEAR(sag / beam, 1.0, kBeamTolerance) << "sag " << sag << " m, beam " << beam << " m";
  EXPECT_NEAR(sag / beam, TipLoadRatio(n), kDiscreteTolerance);
}

TEST_P(Cantilever, TipDeflectionUnderOwnWeightMatchesEulerBernoulli) {
  const int n = GetParam();
  const TetherParams p = StiffTether(n);
  const double beam = CantileverTipDeflectionUnderOwnWeight(p.mass / p.length * kG, p.length,
                                                            p.bending_stiffness);
  const double sag = SettledTipSag(p, kG, 0.0, SpringMode::kImplicit, kIterations);
  EXPECT_NEAR(sag / beam, 1.0, kBeamTolerance) << "sag " << sag << " m, beam " << beam << " m";
  EXPECT_NEAR(sag / beam, OwnWeightRatio(n), kDiscreteTolerance);
}

INSTANTIATE_TEST_SUITE_P(Links, Cantilever, ::testing::Values(10, 40));

// The constraint-row springs (kImplicitRows, 500 iterations) reach the same statics at N = 10: two
// independent implementations of the same backward-Euler spring agree to their solver residue.
TEST(SpringModes, ArticulatedAndRowSpringsAgreeAtTenLinks) {
  const TetherParams p = StiffTether(10);
  const double articulated = SettledTipSag(p, kG, 0.0, SpringMode::kImplicit, kIterations);
  const double rows = SettledTipSag(p, kG, 0.0, SpringMode::kImplicitRows, 500);
  EXPECT_NEAR(articulated / rows, 1.0, kDiscreteTolerance);
}

// The naive layout (every joint EI / l, none at the tip) is the left Riemann sum: its error is the
// factor (N+1)(2N+1)/(2N^2) (docs/physics.md). Our calibrated joints remove it: the two differ by
// more than 10 % at N = 10, so this test fails if the end-joint calibration is lost.
TEST(Cantilever, CalibrationBeatsNaiveLayoutByTheExpectedFactor) {
  const int n = 10;
  const double naive = (n + 1.0) * (2 * n + 1.0) / (2.0 * n * n);
  EXPECT_GT(naive - TipLoadRatio(n), 0.10);
  const TetherParams p = StiffTether(n);
  const TetherDiscretization d = Discretize(p);
  EXPECT_DOUBLE_EQ(d.BendingStiffness(0), 2 * p.bending_stiffness / d.link_length);
  EXPECT_DOUBLE_EQ(d.BendingStiffness(5), p.bending_stiffness / d.link_length);
  EXPECT_DOUBLE_EQ(d.BendingStiffness(n), 2 * p.bending_stiffness / d.link_length);
}

}  // namespace
}  // namespace capsim::tether
