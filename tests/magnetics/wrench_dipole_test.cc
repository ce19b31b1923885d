// Dipole-dipole wrench, eqs. (13)-(14): against an independent computation and the reference
// tables.
#include <gtest/gtest.h>

#include "magnetics/dipole_wrench.h"
#include "magnetics/wrench.h"
#include "magnetics/wrench_reaction.h"
#include "tests/magnetics/wrench_test_util.h"

namespace capsim::magnetics {
namespace {

using wrench_test::Config;
using wrench_test::PointDipoleField;
using wrench_test::RandomConfigs;
using wrench_test::RelativeError;

const MagnetPair kPaper{};

// f = grad(m_c . B_a) by central differences of the test's own dipole field, h = 1e-6 m at
// |p| >= 60 mm: truncation (h/r)^2 ~ 3e-10 relative, roundoff eps |m.B| / (h |f|) ~ eps r / h ~
// 1e-11. 1e-8 relative leaves a 30x margin. tau = m_c x B_a needs no differencing: 1e-13 covers
// rounding.
constexpr double kForceCdTolerance = 1e-8;
constexpr double kTorqueTolerance = 1e-13;

TEST(DipoleWrench, MatchesGradientOfEnergyAndCrossProductOfIndependentField) {
  const double ma_norm = DipoleMomentMagnitude(kPaper.epm);
  const double mc_norm = DipoleMomentMagnitude(kPaper.capsule);
  const double h = 1e-6;
  for (const Config& c : RandomConfigs(kPaper, 200, 0.06, 0.3, 11)) {
    const Eigen::Vector3d m_a = ma_norm * c.ma, m_c = mc_norm * c.mc;
    Eigen::Vector3d f_cd;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d dp = Eigen::Vector3d::Zero();
      dp(k) = h;
      f_cd(k) =
          (m_c.dot(PointDipoleField(m_a, c.p + dp)) - m_c.dot(PointDipoleField(m_a, c.p - dp))) /
          (2 * h);
    }
    const Eigen::Vector3d tau = m_c.cross(PointDipoleField(m_a, c.p));
    const Wrench w = CalcWrench(WrenchModel::kDipole, kPaper, c.p, c.ma, c.mc);
    EXPECT_LT(RelativeError(w.force, f_cd), kForceCdTolerance);
    EXPECT_LT(RelativeError(w.torque, tau), kTorqueTolerance);
  }
}

// docs/magnetics.md prints 6 significant digits: rounding is at most 5e-6 of the last digit's
// place, i.e. <= 1.1e-6 relative for every entry (the worst is -0.461776); 2e-6 leaves a margin.
constexpr double kTableTolerance = 2e-6;
constexpr double kTableD[] = {0.060, 0.080, 0.100, 0.120, 0.150, 0.200};

TEST(DipoleWrench, MatchesCoaxialTableDipoleRow) {
  const double fz[] = {-57.0094, -18.0381, -7.38841, -3.56309, -1.45944, -0.461776};
  for (int i = 0; i < 6; ++i) {
    const Wrench w = CalcWrench(WrenchModel::kDipole, kPaper, Eigen::Vector3d(0, 0, kTableD[i]),
                                Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ());
    EXPECT_NEAR(w.force.z(), fz[i], kTableTolerance * std::abs(fz[i])) << "d = " << kTableD[i];
    EXPECT_NEAR(w.force.head<2>().norm(), 0, 1e-12 * std::abs(fz[i]));
    EXPECT_NEAR(w.torque.norm(), 0, 1e-14);
  }
}

TEST(DipoleWrench, MatchesMidPlaneTableDipoleRow) {
  const double fx[] = {-28.5047, -9.01906, -3.69421, -1.78154, -0.729720, -0.230888};
  for (int i = 0; i < 6; ++i) {
    const Wrench w = CalcWrench(WrenchModel::kDipole, kPaper, Eigen::Vector3d(kTableD[i], 0, 0),
                                Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ());
    EXPECT_NEAR(w.force.x(), fx[i], kTableTolerance * std::abs(fx[i])) << "d = " << kTableD[i];
    EXPECT_NEAR(w.force.tail<2>().norm(), 0, 1e-12 * std::abs(fx[i]));
    EXPECT_NEAR(w.torque.norm(), 0, 1e-14);
  }
}

// Rigid rotation of (p, ma, mc) rotates (f, tau): pure rounding, ~10 flops deep, so 1e-13 relative.
TEST(DipoleWrench, RotatesWithTheConfiguration) {
  std::mt19937_64 rng(5);
  for (const Config& c : RandomConfigs(kPaper, 200, 0.06, 0.3, 12)) {
    const Eigen::Matrix3d Q = wrench_test::RandomRotation(&rng);
    const Wrench w = CalcWrench(WrenchModel::kDipole, kPaper, c.p, c.ma, c.mc);
    const Wrench wq = CalcWrench(WrenchModel::kDipole, kPaper, Q * c.p, Q * c.ma, Q * c.mc);
    EXPECT_LT(RelativeError(wq.force, Q * w.force), 1e-13);
    EXPECT_LT(RelativeError(wq.torque, Q * w.torque), 1e-13);
  }
}

// Newton's third law for two point dipoles: the wrench on the EPM computed by swapping the roles
// (the EPM as the "capsule" at -p) equals CalcReactionOnEpm of the wrench on the capsule.
TEST(DipoleWrench, ReactionOnEpmMatchesSwappedRoles) {
  const MagnetPair swapped{kPaper.capsule, kPaper.epm};
  for (const Config& c : RandomConfigs(kPaper, 100, 0.06, 0.3, 13)) {
    const Wrench on_c = CalcWrench(WrenchModel::kDipole, kPaper, c.p, c.ma, c.mc);
    const Wrench on_a = CalcWrench(WrenchModel::kDipole, swapped, -c.p, c.mc, c.ma);
    const Wrench reaction = CalcReactionOnEpm(c.p, on_c);
    EXPECT_LT(RelativeError(on_a.force, reaction.force), 1e-13);
    EXPECT_LT((on_a.torque - reaction.torque).norm(),
              1e-12 * (on_c.torque.norm() + c.p.norm() * on_c.force.norm()));
  }
}

}  // namespace
}  // namespace capsim::magnetics
