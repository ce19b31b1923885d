// Exact-point wrench: the capsule as a point dipole in the exact EPM field.
#include <gtest/gtest.h>

#include "magnetics/cylinder_field.h"
#include "magnetics/exact_point_wrench.h"
#include "magnetics/wrench.h"
#include "tests/magnetics/wrench_test_util.h"

namespace capsim::magnetics {
namespace {

using wrench_test::Config;
using wrench_test::RandomConfigs;
using wrench_test::RelativeError;

const MagnetPair kPaper{};

// R_WE with Ez = ma: an EPM frame built independently of the model's local radial frame.
Eigen::Matrix3d EpmFrame(const Eigen::Vector3d& ma) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), ma).toRotationMatrix();
}

// Independent path: field and gradient in E from cylinder_field.h, rotated to W, then
// f = gradB_W^T m, tau = m x B_W. Same field, different frames and formulas: rounding only, 1e-12.
TEST(ExactPointWrench, MatchesRotatedCylinderFieldAndGradient) {
  const double mc_norm = DipoleMomentMagnitude(kPaper.capsule);
  for (const Config& c : RandomConfigs(kPaper, 200, 0.06, 0.4, 41)) {
    const Eigen::Matrix3d R_WE = EpmFrame(c.ma);
    Eigen::Vector3d B_E;
    Eigen::Matrix3d gradB_E;
    CalcCylinderFieldAndGradient(kPaper.epm, R_WE.transpose() * c.p, &B_E, &gradB_E);
    const Eigen::Vector3d m = mc_norm * c.mc;
    const Eigen::Vector3d f = (R_WE * gradB_E * R_WE.transpose()).transpose() * m;
    const Eigen::Vector3d tau = m.cross(R_WE * B_E);
    const Wrench w = CalcWrench(WrenchModel::kExactPoint, kPaper, c.p, c.ma, c.mc);
    EXPECT_LT(RelativeError(w.force, f), 1e-12);
    EXPECT_LT(RelativeError(w.torque, tau), 1e-12);
  }
}

// f = grad(m_c . B) by central differences of CalcCylinderField (h = 1e-6 m, nearest edge ring
// >= 7.9 mm: truncation <~ 2e-8, roundoff ~1e-14 |B| / (h |gradB|) <~ 1e-9); 1e-7 relative.
TEST(ExactPointWrench, ForceIsGradientOfEnergyByCentralDifferences) {
  const double mc_norm = DipoleMomentMagnitude(kPaper.capsule);
  const double h = 1e-6;
  for (const Config& c : RandomConfigs(kPaper, 200, 0.06, 0.4, 42)) {
    const Eigen::Matrix3d R_WE = EpmFrame(c.ma);
    const Eigen::Vector3d m = mc_norm * c.mc;
    auto energy = [&](const Eigen::Vector3d& p) {
      return m.dot(R_WE * CalcCylinderField(kPaper.epm, R_WE.transpose() * p));
    };
    Eigen::Vector3d f_cd;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d dp = h * Eigen::Vector3d::Unit(k);
      f_cd(k) = (energy(c.p + dp) - energy(c.p - dp)) / (2 * h);
    }
    EXPECT_LT(
        RelativeError(CalcWrench(WrenchModel::kExactPoint, kPaper, c.p, c.ma, c.mc).force, f_cd),
        1e-7);
  }
}

// Rigid rotation of the configuration rotates the wrench; the model works in a frame built from
// (p, ma) so only rounding differs: 1e-12.
TEST(ExactPointWrench, RotatesWithTheConfiguration) {
  std::mt19937_64 rng(43);
  for (const Config& c : RandomConfigs(kPaper, 200, 0.06, 0.4, 44)) {
    const Eigen::Matrix3d Q = wrench_test::RandomRotation(&rng);
    const Wrench w = CalcWrench(WrenchModel::kExactPoint, kPaper, c.p, c.ma, c.mc);
    const Wrench wq = CalcWrench(WrenchModel::kExactPoint, kPaper, Q * c.p, Q * c.ma, Q * c.mc);
    EXPECT_LT(RelativeError(wq.force, Q * w.force), 1e-12);
    EXPECT_LT(RelativeError(wq.torque, Q * w.torque), 1e-12);
  }
}

// Far away the EPM field tends to the dipole field with a relative correction ~ c (R/r)^2, so
// (exact-point - dipole) / dipole must fall by ~4x per doubling of r: between 1 m and 2 m the ratio
// of the relative differences is 4 to within 10 % (the next term is (R/r)^4 ~ 3e-5).
TEST(ExactPointWrench, TendsToDipoleWrenchWithInverseSquareLaw) {
  for (const Config& c : RandomConfigs(kPaper, 20, 1.0, 1.0, 45)) {
    auto rel = [&](double scale) {
      const Eigen::Vector3d p = scale * c.p;
      const Wrench e = CalcWrench(WrenchModel::kExactPoint, kPaper, p, c.ma, c.mc);
      const Wrench d = CalcWrench(WrenchModel::kDipole, kPaper, p, c.ma, c.mc);
      return (wrench_test::Stack(e) - wrench_test::Stack(d)).head<3>().norm() / d.force.norm();
    };
    const double r1 = rel(1.0), r2 = rel(2.0);
    EXPECT_LT(r1, 5e-3);
    EXPECT_NEAR(r1 / r2, 4.0, 0.4);
  }
}

}  // namespace
}  // namespace capsim::magnetics
