// J_F of the exact-point model (point capsule dipole in the exact EPM field) against central
// differences of CalcWrench, including the ma columns through the explicit formula B_W(p, a).
#include <gtest/gtest.h>

#include <cstdio>

#include "magnetics/exact_point_wrench.h"
#include "magnetics/wrench.h"
#include "tests/magnetics/wrench_test_util.h"

namespace capsim::magnetics {
namespace {

using wrench_test::Config;
using wrench_test::RandomConfigs;

const MagnetPair kPaper{};

// Random poses at 60-300 mm plus curated ones: on the axis (rho = 0 exactly, where the radial
// direction is arbitrary), just off it, in the mid-plane, and near the EPM's edge ring.
std::vector<Config> Configurations() {
  std::vector<Config> c = RandomConfigs(kPaper, 240, 0.06, 0.3, 31);
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d t = Eigen::Vector3d(1, 2, -2).normalized();
  c.push_back({Eigen::Vector3d(0, 0, 0.07), z, t});
  c.push_back({Eigen::Vector3d(0, 0, -0.09), z, -z});
  c.push_back({Eigen::Vector3d(1e-7, 0, 0.08), z, t});
  c.push_back({Eigen::Vector3d(0.07, 0.02, 0), z, t});
  c.push_back({Eigen::Vector3d(0.065, 0, 0.065), z, t});
  c.push_back({Eigen::Vector3d(0.05, -0.03, 0.12), Eigen::Vector3d(0.6, 0, 0.8), t});
  return c;
}

// h_p = 1e-6 m. The nearest field singularity (the EPM edge ring) is >= 7.9 mm away (validation),
// so the CD truncation of a block is <~ (h / 7.9 mm)^2 ~ 2e-8 relative, typically (h / 0.1 m)^2 ~
// 1e-10; roundoff (field accurate to ~1e-14) eps_B r / h <~ 1e-9. h_m = 1e-6: rotating/scaling the
// axis by 1e-6 moves the field point by <= 0.3 um, the same order. 1e-6 per block leaves >= 50x.
constexpr double kHp = 1e-6, kHm = 1e-6, kBlockTolerance = 1e-6;

TEST(ExactPointJacobian, EveryBlockMatchesCentralDifferences) {
  const std::vector<Config> configs = Configurations();
  ASSERT_GE(configs.size(), 200u);
  const auto worst =
      wrench_test::WorstBlockErrors(WrenchModel::kExactPoint, kPaper, configs, kHp, kHm);
  for (int b = 0; b < 6; ++b) {
    std::printf("exact-point %s worst relative error %.2e\n",
                wrench_test::BlockName(3 * (b / 3), 3 * (b % 3)), worst[b]);
    EXPECT_LT(worst[b], kBlockTolerance) << wrench_test::BlockName(3 * (b / 3), 3 * (b % 3));
  }
}

// Physical rates (p_dot = v, m^_dot = omega x m^): J_F gives the time derivative of the wrench. CD
// in t with dt = 1e-5 s, |v| = 0.05 m/s, |omega| = 2 rad/s: motion per step <= 0.5 um and 2e-5 rad,
// truncation <~ 1e-9, roundoff <~ 1e-9 relative; 1e-7 leaves a 100x margin.
TEST(ExactPointJacobian, AppliedToPhysicalRatesGivesWrenchRate) {
  std::mt19937_64 rng(32);
  for (const Config& c : RandomConfigs(kPaper, 200, 0.06, 0.3, 33)) {
    const Eigen::Vector3d v = 0.05 * wrench_test::RandomUnit(&rng);
    const Eigen::Vector3d wa = 2 * wrench_test::RandomUnit(&rng);
    const Eigen::Vector3d wc = 2 * wrench_test::RandomUnit(&rng);
    Wrench w;
    WrenchJacobian J;
    ASSERT_TRUE(CalcWrenchAndJacobian(WrenchModel::kExactPoint, kPaper, c.p, c.ma, c.mc, &w, &J));
    Eigen::Matrix<double, 9, 1> rates;
    rates << v, wa.cross(c.ma), wc.cross(c.mc);
    const wrench_test::Vector6d predicted = J * rates;
    const wrench_test::Vector6d measured = wrench_test::WrenchRateByCentralDifference(
        WrenchModel::kExactPoint, kPaper, c, v, wa, wc, 1e-5);
    EXPECT_LT(wrench_test::RelativeError(predicted.head<3>(), measured.head<3>()), 1e-7);
    EXPECT_LT(wrench_test::RelativeError(predicted.tail<3>(), measured.tail<3>()), 1e-7);
  }
}

// The wrench that comes with J_F is CalcWrench's (two code paths: Cartesian Hessian in the local
// frame vs. the explicit formula), to rounding: 1e-12 relative.
TEST(ExactPointJacobian, WrenchAgreesWithCalcWrench) {
  for (const Config& c : Configurations()) {
    Wrench w;
    WrenchJacobian J;
    ASSERT_TRUE(CalcWrenchAndJacobian(WrenchModel::kExactPoint, kPaper, c.p, c.ma, c.mc, &w, &J));
    const Wrench w2 = CalcWrench(WrenchModel::kExactPoint, kPaper, c.p, c.ma, c.mc);
    EXPECT_LT(wrench_test::RelativeError(w.force, w2.force), 1e-12);
    EXPECT_LT(wrench_test::RelativeError(w.torque, w2.torque), 1e-12);
  }
}

TEST(ExactPointJacobian, RefusesNonUnitEpmAxisAndTheExactModel) {
  Wrench w;
  WrenchJacobian J;
  const Eigen::Vector3d p(0.02, 0.01, 0.1), z = Eigen::Vector3d::UnitZ();
  EXPECT_FALSE(CalcWrenchAndJacobian(WrenchModel::kExactPoint, kPaper, p, 1.01 * z, z, &w, &J));
  EXPECT_FALSE(CalcWrenchAndJacobian(WrenchModel::kExact, kPaper, p, z, z, &w, &J));
  EXPECT_TRUE(CalcWrenchAndJacobian(WrenchModel::kExactPoint, kPaper, p, z, z, &w, &J));
}

// Far from the EPM its field tends to the dipole's, so the exact-point J_F tends to the dipole J_F
// with the (R/r)^2 law: at 2 m, (0.0718 / 2)^2 ~ 1.3e-3, so < 5e-3 relative per block row. Only
// rotations of ma are physical; along ma the two models extend differently off the unit sphere (the
// dipole is linear in ma, the explicit formula is not), so the ma columns are compared on the
// tangent plane, J_ma (I - ma ma^T), which is all that J_F applied to omega x ma uses.
TEST(ExactPointJacobian, TendsToDipoleJacobianFarAway) {
  for (const Config& c : RandomConfigs(kPaper, 20, 2.0, 2.0, 34)) {
    WrenchJacobian J_ep, J_d;
    Wrench w;
    ASSERT_TRUE(
        CalcWrenchAndJacobian(WrenchModel::kExactPoint, kPaper, c.p, c.ma, c.mc, &w, &J_ep));
    ASSERT_TRUE(CalcWrenchAndJacobian(WrenchModel::kDipole, kPaper, c.p, c.ma, c.mc, &w, &J_d));
    Eigen::Matrix<double, 9, 9> tangent = Eigen::Matrix<double, 9, 9>::Identity();
    tangent.block<3, 3>(3, 3) -= c.ma * c.ma.transpose();
    const WrenchJacobian diff = (J_ep - J_d) * tangent;
    const double scale_f = J_d.topRows<3>().cwiseAbs().maxCoeff();
    const double scale_t = J_d.bottomRows<3>().cwiseAbs().maxCoeff();
    EXPECT_LT(diff.topRows<3>().cwiseAbs().maxCoeff(), 5e-3 * scale_f);
    EXPECT_LT(diff.bottomRows<3>().cwiseAbs().maxCoeff(), 5e-3 * scale_t);
  }
}

}  // namespace
}  // namespace capsim::magnetics
