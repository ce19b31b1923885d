// J_F of the dipole-dipole model, eqs. (29)-(35) with the corrected T_p, against central
// differences.
#include <gtest/gtest.h>

#include <cstdio>

#include "magnetics/dipole_wrench.h"
#include "magnetics/wrench.h"
#include "common/skew.h"
#include "tests/magnetics/wrench_test_util.h"

namespace capsim::magnetics {
namespace {

using wrench_test::Config;
using wrench_test::RandomConfigs;

const MagnetPair kPaper{};

// h_p = 1e-6 m at |p| in [60, 300] mm: truncation (h/r)^2 <= 3e-10 relative; roundoff
// eps r / h <= 6e-11. The wrench is bilinear in ma, mc, so their differences (h_m = 1e-6) have no
// truncation error, only roundoff eps / h ~ 2e-10. 1e-7 per block leaves a >100x margin.
constexpr double kHp = 1e-6, kHm = 1e-6, kBlockTolerance = 1e-7;

TEST(DipoleJacobian, EveryBlockMatchesCentralDifferencesOver200Configurations) {
  const auto configs = RandomConfigs(kPaper, 250, 0.06, 0.3, 21);
  const auto worst = wrench_test::WorstBlockErrors(WrenchModel::kDipole, kPaper, configs, kHp, kHm);
  for (int b = 0; b < 6; ++b) {
    std::printf("dipole %s worst relative error %.2e\n",
                wrench_test::BlockName(3 * (b / 3), 3 * (b % 3)), worst[b]);
    EXPECT_LT(worst[b], kBlockTolerance) << wrench_test::BlockName(3 * (b / 3), 3 * (b % 3));
  }
}

// Eq. (33) as printed: the second term lacks 1/|p|^3 (3k/|p| instead of 3k/|p|^4).
Eigen::Matrix3d PrintedTp(const MagnetPair& magnets, const Config& c) {
  const double k = kMu0 / (4 * kPi) * DipoleMomentMagnitude(magnets.epm) *
                   DipoleMomentMagnitude(magnets.capsule);
  const double r = c.p.norm();
  const Eigen::Vector3d ph = c.p / r;
  const Eigen::Matrix3d PP = ph * ph.transpose();
  const Eigen::Matrix3d G = Eigen::Matrix3d::Identity() - PP;
  const Eigen::Matrix3d D = 3 * PP - Eigen::Matrix3d::Identity();
  return 3 * k *
         (Skew(c.mc / (r * r * r)) * (ph * c.ma.transpose() * G / r + G / r * ph.dot(c.ma)) +
          Skew(D * c.ma) * (c.mc * ph.transpose() / r));
}

// The same comparison that the corrected block passes to 1e-7 fails for the printed block by far
// more than 10 % in almost every configuration (the missing 1/|p|^3 is ~10^3-10^4 at these |p|).
TEST(DipoleJacobian, PrintedTpWouldFailTheSameCheck) {
  int failures = 0;
  const auto configs = RandomConfigs(kPaper, 200, 0.06, 0.3, 22);
  for (const Config& c : configs) {
    WrenchJacobian J_cd =
        wrench_test::CentralDifferenceJacobian(WrenchModel::kDipole, kPaper, c, kHp, kHm);
    WrenchJacobian J_printed = J_cd;
    J_printed.block<3, 3>(3, 0) = PrintedTp(kPaper, c);
    if (wrench_test::BlockRelativeError(J_printed, J_cd, 3, 0) > 0.1) ++failures;
  }
  std::printf("printed T_p off by > 10 %% in %d of 200 configurations\n", failures);
  EXPECT_GE(failures, 190);
}

// Applied to physical rates (p_dot = v, m^_dot = omega x m^) J_F gives the time derivative of the
// wrench. Central difference in t with dt = 1e-5 s at |v| ~ 0.05 m/s, |omega| ~ 2 rad/s:
// truncation (2e-5)^2 / 6 ~ 1e-10 relative, roundoff eps / (dt * rate) ~ 1e-11. 1e-8 is a 100x
// margin.
TEST(DipoleJacobian, AppliedToPhysicalRatesGivesWrenchRate) {
  std::mt19937_64 rng(23);
  for (const Config& c : RandomConfigs(kPaper, 200, 0.06, 0.3, 24)) {
    const Eigen::Vector3d v = 0.05 * wrench_test::RandomUnit(&rng);
    const Eigen::Vector3d wa = 2 * wrench_test::RandomUnit(&rng);
    const Eigen::Vector3d wc = 2 * wrench_test::RandomUnit(&rng);
    Wrench w;
    WrenchJacobian J;
    ASSERT_TRUE(CalcWrenchAndJacobian(WrenchModel::kDipole, kPaper, c.p, c.ma, c.mc, &w, &J));
    Eigen::Matrix<double, 9, 1> rates;
    rates << v, wa.cross(c.ma), wc.cross(c.mc);
    const wrench_test::Vector6d predicted = J * rates;
    const wrench_test::Vector6d measured = wrench_test::WrenchRateByCentralDifference(
        WrenchModel::kDipole, kPaper, c, v, wa, wc, 1e-5);
    EXPECT_LT(wrench_test::RelativeError(predicted.head<3>(), measured.head<3>()), 1e-8);
    EXPECT_LT(wrench_test::RelativeError(predicted.tail<3>(), measured.tail<3>()), 1e-8);
  }
}

// The wrench returned with the Jacobian is the wrench of CalcWrench, bit for bit (same code path).
TEST(DipoleJacobian, WrenchAgreesWithCalcWrench) {
  for (const Config& c : RandomConfigs(kPaper, 20, 0.06, 0.3, 25)) {
    Wrench w;
    WrenchJacobian J;
    ASSERT_TRUE(CalcWrenchAndJacobian(WrenchModel::kDipole, kPaper, c.p, c.ma, c.mc, &w, &J));
    const Wrench w2 = CalcWrench(WrenchModel::kDipole, kPaper, c.p, c.ma, c.mc);
    EXPECT_EQ(w.force, w2.force);
    EXPECT_EQ(w.torque, w2.torque);
  }
}

}  // namespace
}  // namespace capsim::magnetics
