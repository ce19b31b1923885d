// Tests of the exact cylinder field (magnetics/cylinder_field.h) and of Bulirsch's cel.
// The reference for the closed form is an independent long-double integration of eq. (2) of the
// paper (tests/magnetics/field_reference.h); derivatives are checked against central differences.
#include "magnetics/cylinder_field.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "magnetics/cel.h"
#include "magnetics/cylinder_axisymmetric.h"
#include "magnetics/dipole_field.h"
#include "tests/magnetics/field_reference.h"

namespace capsim::magnetics {
namespace {

using testing::Real;
using testing::ReferenceCylinder;
using testing::ReferenceFieldRhoZ;
using Hessian = std::array<Eigen::Matrix3d, 3>;

// A unit cylinder with L = 2R (the paper's EPM aspect), a flat disk and a slender rod.
const CylinderMagnet kUnit{1.0, 2.0, 1.0};
const CylinderMagnet kDisk{0.01, 0.002, 1.3};
const CylinderMagnet kRod{0.002, 0.03, 1.2};

ReferenceCylinder ToReference(const CylinderMagnet& m) {
  return {static_cast<Real>(m.radius), static_cast<Real>(m.length),
          static_cast<Real>(m.remanence)};
}

// Reference B at a Cartesian point (the reference works in (rho, z)).
Eigen::Vector3d ReferenceField(const CylinderMagnet& m, const Eigen::Vector3d& p) {
  const Real x = p.x(), y = p.y();
  const Real rho = std::sqrt(x * x + y * y);
  const std::pair<Real, Real> b = ReferenceFieldRhoZ(ToReference(m), rho, p.z());
  if (rho == 0) return Eigen::Vector3d(0, 0, static_cast<double>(b.second));
  return Eigen::Vector3d(static_cast<double>(b.first * x / rho),
                         static_cast<double>(b.first * y / rho), static_cast<double>(b.second));
}

Eigen::Vector3d Cyl(double rho, double phi, double z) {
  return Eigen::Vector3d(rho * std::cos(phi), rho * std::sin(phi), z);
}

// ---------------------------------------------------------------------------------------------
// cel

// cel's defining integral by adaptive Gauss-Kronrod in long double (p >= 0 only: no pole), to
// 1e-18 of the integral of |integrand| (a first, loose pass sets that scale).
Real CelQuadrature(Real kc, Real p, Real a, Real b) {
  auto f = [&](Real t) -> std::pair<Real, Real> {
    const Real c2 = std::cos(t) * std::cos(t), s2 = std::sin(t) * std::sin(t);
    return {(a * c2 + b * s2) / ((c2 + p * s2) * std::sqrt(c2 + kc * kc * s2)), 0};
  };
  auto f_abs = [&](Real t) -> std::pair<Real, Real> { return {std::fabs(f(t).first), 0}; };
  constexpr Real kHalfPi = 1.570796326794896619231321691639751L;
  const Real scale = testing::IntegrateGk15(f_abs, 0, kHalfPi, 1e-6L).first;
  return testing::IntegrateGk15(f, 0, kHalfPi, 1e-18L * scale).first;
}

// Quadrature to 1e-18 relative in long double is exact to double rounding. cel's stopping rule
// (means agree to 1e-8, error ~1e-16 after the quadratic step) plus ~10 roundings of the iteration
// give a few eps: 1e-14 relative to the integral of |integrand| leaves a margin of ~20.
TEST(Cel, MatchesQuadratureIncludingPZero) {
  constexpr double kTol = 1e-14;
  for (double kc : {1e-4, 0.01, 0.3, 0.999, 1.0, 2.5}) {
    for (double p : {0.0, 1e-10, 1e-4, 0.3, 1.0, 7.0}) {
      for (const auto& ab : {std::pair<double, double>{1, 1}, {1, -1}, {0.3, 2.0}, {1, 0}}) {
        // p = 0 is integrable only with b = 0 (b sin^2 / cos^2 diverges), the cylinder's case.
        if (p == 0 && ab.second != 0) continue;
        const double got = Cel(kc, p, ab.first, ab.second);
        const Real want = CelQuadrature(kc, p, ab.first, ab.second);
        const Real scale = CelQuadrature(kc, p, std::fabs(ab.first), std::fabs(ab.second));
        EXPECT_NEAR(got, static_cast<double>(want), kTol * static_cast<double>(scale))
            << "kc=" << kc << " p=" << p << " a=" << ab.first << " b=" << ab.second;
      }
    }
  }
}

// kc = 1 has the elementary closed forms (u = tan t):
//   p > 0: (pi/2) (a + b / sqrt(p)) / (1 + sqrt(p));  p < 0 (principal value): (pi/2) (a - b) / (1 - p).
// They exercise Bulirsch's p < 0 transformation, which no quadrature above covers. Tolerance: a
// few roundings, 1e-15 relative.
TEST(Cel, MatchesElementaryClosedFormAtUnitKcForBothSignsOfP) {
  constexpr double kTol = 4e-15;
  constexpr double kHalfPi = 1.5707963267948966;
  for (double p : {-50.0, -3.0, -0.5, -1e-6, 1e-6, 0.25, 4.0}) {
    for (const auto& ab : {std::pair<double, double>{1, 1}, {1, -1}, {0.3, 2.0}}) {
      const double a = ab.first, b = ab.second;
      const double want = p > 0 ? kHalfPi * (a + b / std::sqrt(p)) / (1 + std::sqrt(p))
                                : kHalfPi * (a - b) / (1 - p);
      EXPECT_NEAR(Cel(1.0, p, a, b), want, kTol * (std::fabs(want) + std::fabs(a) + std::fabs(b)))
          << "p=" << p << " a=" << a << " b=" << b;
    }
  }
}

TEST(Cel, ClassicalIntegralsKAndE) {
  // K(k = 1/sqrt 2) = Gamma(1/4)^2 / (4 sqrt(pi)), E from Legendre's relation at that modulus:
  // 2 E K - K^2 = pi / 2.
  const double kc = std::sqrt(0.5);
  const double K = 1.8540746773013719;
  EXPECT_NEAR(Cel(kc, 1, 1, 1), K, 4e-16 * K);
  const double E = (kPi / 2 + K * K) / (2 * K);
  EXPECT_NEAR(Cel(kc, 1, 1, kc * kc), E, 4e-16 * E);
  EXPECT_TRUE(std::isinf(Cel(0.0, 1, 1, 1)));
}

// ---------------------------------------------------------------------------------------------
// Closed form against the Biot-Savart integral of eq. (2)

struct NamedPoint {
  const char* where;
  double rho_over_r;  // rho / R
  double z_over_b;    // z / (L/2)
};

// Every class of point where the field formulas need care (the axis, the end faces, the wall, the
// edges, the far field, both sides of each branch switch), in units of R and L/2.
const std::vector<NamedPoint>& ReferencePoints() {
  static const std::vector<NamedPoint> pts = {
      {"centre", 0, 0},
      {"axis inside", 0, 0.6},
      {"axis on end face", 0, 1.0},
      {"axis just outside", 0, 1.05},
      {"axis out", 0, 3.0},
      {"axis far", 0, 40.0},
      {"near axis, axis-series branch", 3e-4, 2.5},
      {"near axis, closed-form branch", 3e-3, 0.5},
      {"mid-plane inside", 0.5, 0},
      {"mid-plane outside", 2.0, 0},
      {"mid-plane far", 30.0, 0},
      {"inside", 0.7, 0.4},
      {"inside", 0.9, -0.8},
      {"1e-4 R inside the wall", 1 - 1e-4, 0.3},
      {"1e-4 R outside the wall", 1 + 1e-4, 0.3},
      {"on the wall, mid-plane", 1.0, 0},
      {"on the wall", 1.0, 0.6},
      {"on the wall line outside", 1.0, 1.3},
      {"1e-3 R off the edge, radially out", 1 + 1e-3, 1.0},
      {"1e-3 R off the edge, radially in", 1 - 1e-3, 1.0},
      {"1e-3 R off the edge, above", 1.0, 1.001},
      {"1e-3 R off the edge, diagonal", 1 + 7e-4, -1 - 7e-4},
      {"near end face", 0.5, 1.0001},
      {"diagonal", 3.0, 4.0},
      {"far, closed-form side of the switch", 9.0, 10.0},
      {"far, multipole side of the switch", 12.0, 12.0},
      {"far", 120.0, -160.0},
      {"far on the axis", 1e-3, 500.0},
      {"very far", 3000.0, 4000.0},
  };
  return pts;
}

// The required accuracy: 1e-9 of |B|, per component. The reference itself is good to ~1e-15 (long
// double, adaptive tolerance 1e-15); the implementation measures below 1e-11 everywhere here
// (worst: the axis at 40 b, where the closed form's end terms cancel); the test prints the worst.
TEST(CylinderField, ClosedFormMatchesBiotSavartIntegralEverywhere) {
  constexpr double kTol = 1e-9;
  double worst = 0;
  for (const CylinderMagnet& m : {kUnit, kPaperEpm, kDisk, kRod}) {
    const double R = m.radius, b = 0.5 * m.length;
    for (const NamedPoint& np : ReferencePoints()) {
      // On the wall take phi = 0 so that rho == R exactly (else the rounding of x, y decides the
      // side of the current sheet, and the two sides differ by Br).
      const double phi = np.rho_over_r == 1.0 ? 0.0 : 0.7;
      const Eigen::Vector3d p = Cyl(np.rho_over_r * R, phi, np.z_over_b * b);
      ASSERT_TRUE(IsFieldDefined(m, p)) << np.where;
      const Eigen::Vector3d want = ReferenceField(m, p);
      const Eigen::Vector3d got = CalcCylinderField(m, p);
      const double err = (got - want).cwiseAbs().maxCoeff() / want.norm();
      worst = std::max(worst, err);
      EXPECT_LT(err, kTol) << np.where << " R=" << R << " L=" << m.length << " got "
                           << got.transpose() << " want " << want.transpose();
      // The (rho, z) entry point agrees with the Cartesian one, to the field's change over the
      // rounding of rho = hypot(x, y) (1 ulp; next to an edge |dB/drho| ~ |B| R / d): 1e-12.
      const Eigen::Vector2d rz = CalcCylinderFieldRhoZ(m, np.rho_over_r * R, np.z_over_b * b);
      EXPECT_NEAR(rz.y(), got.z(), 1e-12 * want.norm()) << np.where;
      EXPECT_NEAR(rz.x(), got.x() * std::cos(phi) + got.y() * std::sin(phi), 1e-12 * want.norm())
          << np.where;
    }
  }
  std::printf("worst |closed form - Biot-Savart| / |B| = %.3g\n", worst);
}

// The reference's elementary z' integration checked by doing z' numerically too. The nested
// quadrature is run at 1e-13; agreement to 1e-11 of |B| shows both are what they claim.
TEST(CylinderField, ReferenceAgreesWithTwoDimensionalQuadrature) {
  const ReferenceCylinder m = ToReference(kUnit);
  for (const auto& rz : {std::pair<Real, Real>{0.4L, 0.3L}, {1.7L, -0.6L}, {0.8L, 1.9L}}) {
    const auto semi = ReferenceFieldRhoZ(m, rz.first, rz.second);
    const auto full = testing::ReferenceFieldDoubleQuadrature(m, rz.first, rz.second);
    const Real norm = std::hypot(semi.first, semi.second);
    EXPECT_LT(std::fabs(semi.first - full.first) / norm, 1e-11L);
    EXPECT_LT(std::fabs(semi.second - full.second) / norm, 1e-11L);
  }
}

// On the axis the field is elementary: B_z = (Br/2)[(z+b)/sqrt((z+b)^2+R^2) - (z-b)/sqrt(...)],
// B_x = B_y = 0 exactly. Evaluated here in long double; the implementation's cancellation of
// the two end terms costs ~(z/R)^3 eps, below 1e-13 up to 10 R.
TEST(CylinderField, AxisIsExactAndRadialComponentZero) {
  for (const CylinderMagnet& m : {kUnit, kPaperEpm, kDisk}) {
    const long double a = m.radius, b = 0.5L * m.length;
    for (double z_over_r : {-10.0, -1.0, 0.0, 0.3, 1.0, 2.0, 10.0}) {
      const long double z = z_over_r * a;
      const long double want =
          0.5L * m.remanence *
          ((z + b) / std::sqrt((z + b) * (z + b) + a * a) -
           (z - b) / std::sqrt((z - b) * (z - b) + a * a));
      const Eigen::Vector3d got = CalcCylinderField(m, Eigen::Vector3d(0, 0, z));
      EXPECT_EQ(got.x(), 0.0);
      EXPECT_EQ(got.y(), 0.0);
      EXPECT_NEAR(got.z(), static_cast<double>(want), 1e-13 * std::fabs(static_cast<double>(want)));
      Eigen::Matrix3d gradB;
      Hessian hessB;
      Eigen::Vector3d B;
      CalcCylinderFieldHessian(m, Eigen::Vector3d(0, 0, z), &B, &gradB, &hessB);
      EXPECT_EQ(B.x(), 0.0);
      EXPECT_EQ(B.y(), 0.0);
      EXPECT_TRUE(gradB.allFinite() && hessB[0].allFinite() && hessB[2].allFinite());
    }
  }
}

// Across the side wall B_z jumps by mu0 K = mu0 M = Br (the current sheet) and B_rho is
// continuous; on the sheet the closed form gives the mean. The jump over +-1e-9 R differs from Br
// by O(1e-9) (the field's slope); 1e-7 Br leaves room for the log-singular slope near the edges.
TEST(CylinderField, SideWallJumpIsRemanenceAndWallValueIsTheMean) {
  for (const CylinderMagnet& m : {kUnit, kPaperEpm}) {
    const double R = m.radius, b = 0.5 * m.length;
    for (double z_over_b : {0.0, 0.5, -0.9}) {
      const double z = z_over_b * b;
      const Eigen::Vector3d in = CalcCylinderField(m, Cyl(R * (1 - 1e-9), 0.3, z));
      const Eigen::Vector3d out = CalcCylinderField(m, Cyl(R * (1 + 1e-9), 0.3, z));
      const Eigen::Vector3d on = CalcCylinderField(m, Cyl(R, 0.3, z));
      EXPECT_NEAR(in.z() - out.z(), m.remanence, 1e-7 * m.remanence);
      EXPECT_NEAR(on.z(), 0.5 * (in.z() + out.z()), 1e-7 * m.remanence);
      EXPECT_NEAR((in - out).head<2>().norm(), 0.0, 1e-7 * m.remanence);
    }
    // Beyond the end faces there is no sheet: no jump.
    const Eigen::Vector3d in = CalcCylinderField(m, Cyl(R * (1 - 1e-9), 0.3, 1.5 * b));
    const Eigen::Vector3d out = CalcCylinderField(m, Cyl(R * (1 + 1e-9), 0.3, 1.5 * b));
    EXPECT_NEAR((in - out).norm(), 0.0, 1e-7 * m.remanence);
  }
}

// docs/magnetics.md: |B| of the paper's EPM, exact, to its 6 printed decimals (T).
TEST(CylinderField, MatchesMagneticsMdFigures) {
  constexpr double kHalfLastDigit = 0.5e-6;  // the table's rounding
  struct Row {
    Eigen::Vector3d p;
    double magnitude;
  };
  for (const Row& row : {Row{{0, 0, 0.060}, 0.540799}, Row{{0, 0, 0.100}, 0.186457},
                         Row{{0, 0, 0.150}, 0.058740}, Row{{0.060, 0, 0}, 0.216831},
                         Row{{0.100, 0, 0}, 0.079811}, Row{{0.150, 0, 0}, 0.026946}}) {
    EXPECT_NEAR(CalcCylinderField(kPaperEpm, row.p).norm(), row.magnitude, kHalfLastDigit)
        << row.p.transpose();
  }
}

// Far away the exact field tends to the dipole m = Br V / mu0 with relative error c (R/r)^2,
// c = +0.500 on the axis and -0.375 in the mid-plane for L = 2R (from the octupole, a_3/a_1 =
// 2 b^2 - 1.5 R^2). With the next term the scaled error is c + O((R/r)^2), so the distance to c
// must shrink ~4x per doubling of r. r = 8 R and 16 R use the closed form, 32 R and up the
// multipole branch.
TEST(CylinderField, ApproachesDipoleWithInverseSquareLaw) {
  for (const CylinderMagnet& m : {kUnit, kPaperEpm}) {
    const double R = m.radius;
    const Eigen::Vector3d moment(0, 0, DipoleMomentMagnitude(m));
    for (const auto& dir_c : {std::pair<Eigen::Vector3d, double>{Eigen::Vector3d(0, 0, 1), 0.5},
                              {Eigen::Vector3d(0.6, 0.8, 0), -0.375}}) {
      double previous_gap = std::numeric_limits<double>::infinity();
      for (double r_over_r : {8.0, 16.0, 32.0, 64.0, 128.0}) {
        const Eigen::Vector3d p = r_over_r * R * dir_c.first;
        const Eigen::Vector3d exact = CalcCylinderField(m, p);
        const Eigen::Vector3d dipole = CalcDipoleField(moment, p);
        // Both fields are along z here; compare the z components (signed).
        const double scaled = (exact.z() - dipole.z()) / dipole.z() * r_over_r * r_over_r;
        const double gap = std::fabs(scaled - dir_c.second);
        EXPECT_LT(gap, 0.3 * previous_gap) << "r/R=" << r_over_r;
        previous_gap = gap;
      }
      EXPECT_LT(previous_gap, 1e-3);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Derivatives

// Sample points (units of R and b = L/2), including the singular corners of the implementation:
// the axis itself, both sides of the axis-series switch, the mid-plane, inside, near the wall, near
// the edges, and both sides of the far-field switch.
std::vector<Eigen::Vector3d> DerivativePoints(const CylinderMagnet& m) {
  const double R = m.radius, b = 0.5 * m.length;
  const double l_axis = std::hypot(R, 1.5 * b - b);  // axis point (0, 1.5 b) to the edge ring
  const double rs = cylinder_internal::kAxisSeriesRatio * l_axis;
  const double rfar = cylinder_internal::kFarFieldRatio * std::hypot(R, b);
  return {
      {0, 0, 1.5 * b},                       // on the axis
      Cyl(1e-7 * R, 0.4, 1.5 * b),           // almost on it
      Cyl(0.9 * rs, 1.1, 1.5 * b),           // axis series
      Cyl(1.1 * rs, 1.1, 1.5 * b),           // closed form just outside the series
      Cyl(0.02 * R, 2.0, 0.1 * b),           // near axis inside
      {0, 0, 0},                             // centre
      Cyl(0.4 * R, 0.3, 0),                  // mid-plane inside
      Cyl(2.5 * R, -0.7, 0),                 // mid-plane outside
      Cyl(0.6 * R, 0.9, 0.7 * b),            // inside
      Cyl(0.8 * R, 2.9, -1.0 * b),           // on the end face
      Cyl(0.95 * R, 0.2, 0.3 * b),           // 0.05 R inside the wall
      Cyl(1.05 * R, 0.2, -0.3 * b),          // 0.05 R outside the wall
      Cyl(1.1 * R, 1.3, 1.1 * b),            // near an edge
      Cyl(1.5 * R, 4.0, 2.0 * b),            // outside
      Cyl(3.0 * R, 5.0, -4.0 * b),           // outside
      Cyl(0.7 * rfar, 0.5, 0.7 * rfar),      // closed form just inside the far switch
      Cyl(0.72 * rfar, 0.5, 0.72 * rfar),    // multipole just outside it
      Cyl(1e-3 * R, 0.5, 1.5 * rfar),        // multipole near the axis
  };
}

// Distance to the nearest non-smooth place (the side-wall sheet) or the overall size scale:
// the central-difference step is 1e-5 of it.
double LocalScale(const CylinderMagnet& m, const Eigen::Vector3d& p) {
  const double R = m.radius, b = 0.5 * m.length;
  const double rho = std::hypot(p.x(), p.y());
  const double dz = std::max(0.0, std::fabs(p.z()) - b);
  const double to_sheet = std::hypot(rho - R, dz);
  return std::min(std::max(p.norm(), R), to_sheet);
}

Eigen::Matrix3d CentralDifferenceOfField(const CylinderMagnet& m, const Eigen::Vector3d& p,
                                         double h) {
  Eigen::Matrix3d d;
  for (int j = 0; j < 3; ++j) {
    const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(j);
    d.col(j) = (CalcCylinderField(m, p + e) - CalcCylinderField(m, p - e)) / (2 * h);
  }
  return d;
}

Hessian CentralDifferenceOfGradient(const CylinderMagnet& m, const Eigen::Vector3d& p, double h) {
  Hessian d;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(k);
    const Eigen::Matrix3d dg =
        (CalcCylinderFieldGradient(m, p + e) - CalcCylinderFieldGradient(m, p - e)) / (2 * h);
    for (int i = 0; i < 3; ++i) d[i].col(k) = dg.row(i).transpose();
  }
  return d;
}

double HessianNorm(const Hessian& h) {
  return std::sqrt(h[0].squaredNorm() + h[1].squaredNorm() + h[2].squaredNorm());
}

// Step h = 1e-5 l (l: LocalScale): truncation h^2 |d3B| / 6 ~ 2e-11 |B| / l, roundoff
// eps |B| / h ~ 2e-11 |B| / l. The budget is therefore set against |gradB| + |B| / l (the second
// term matters where the gradient is small, e.g. zero at the centre): 1e-8 of it leaves a margin of
// ~100 for the constants (the measured worst is ~3e-10).
TEST(CylinderField, GradientMatchesCentralDifference) {
  constexpr double kTol = 1e-8;
  for (const CylinderMagnet& m : {kUnit, kPaperEpm, kRod}) {
    for (const Eigen::Vector3d& p : DerivativePoints(m)) {
      const double l = LocalScale(m, p);
      const double h = 1e-5 * l;
      Eigen::Vector3d B;
      Eigen::Matrix3d gradB;
      CalcCylinderFieldAndGradient(m, p, &B, &gradB);
      const Eigen::Matrix3d fd = CentralDifferenceOfField(m, p, h);
      EXPECT_LE((gradB - fd).norm(), kTol * (gradB.norm() + B.norm() / l))
          << "p=" << p.transpose() << "\n" << gradB << "\nfd\n" << fd;
      // The one-call forms agree (the field-only call skips the jets: rounding differs).
      EXPECT_EQ((CalcCylinderFieldGradient(m, p) - gradB).norm(), 0.0);
      EXPECT_LE((CalcCylinderField(m, p) - B).norm(), 1e-14 * B.norm()) << p.transpose();
    }
  }
}

// Same step and error budget as the gradient test, one derivative higher (central differences of
// the analytic gradient; the floor is |B| / l^2). The Hessian call's B and gradB equal the lower-order calls' to rounding.
TEST(CylinderField, HessianMatchesCentralDifferenceOfGradient) {
  constexpr double kTol = 1e-8;
  for (const CylinderMagnet& m : {kUnit, kPaperEpm, kRod}) {
    for (const Eigen::Vector3d& p : DerivativePoints(m)) {
      const double l = LocalScale(m, p);
      const double h = 1e-5 * l;
      Eigen::Vector3d B;
      Eigen::Matrix3d gradB;
      Hessian hessB;
      CalcCylinderFieldHessian(m, p, &B, &gradB, &hessB);
      const Hessian fd = CentralDifferenceOfGradient(m, p, h);
      Hessian diff;
      for (int i = 0; i < 3; ++i) diff[i] = hessB[i] - fd[i];
      EXPECT_LE(HessianNorm(diff), kTol * (HessianNorm(hessB) + B.norm() / (l * l)))
          << "p=" << p.transpose();
      Eigen::Vector3d B1;
      Eigen::Matrix3d gradB1;
      CalcCylinderFieldAndGradient(m, p, &B1, &gradB1);
      EXPECT_LE((B - B1).norm(), 1e-14 * B.norm());
      EXPECT_LE((gradB - gradB1).norm(), 1e-12 * (gradB.norm() + B.norm() / l));
    }
  }
}

// Away from the side-wall current, div B = 0 and curl B = 0 (inside too: M is uniform, so
// curl M = 0 and div(H + M) = 0). The analytic gradient builds dBz/dz and dBz/drho from these
// identities, so for it this is a consistency check; the central-difference gradient of the
// field (step and error as above, 1e-8 of |gradB|) is the independent evidence.
TEST(CylinderField, DivergenceAndCurlVanishOutsideTheSheet) {
  constexpr double kTolAnalytic = 1e-14;
  constexpr double kTolDifference = 1e-8;
  for (const CylinderMagnet& m : {kUnit, kPaperEpm}) {
    for (const Eigen::Vector3d& p : DerivativePoints(m)) {
      const Eigen::Matrix3d g = CalcCylinderFieldGradient(m, p);
      const double floor = CalcCylinderField(m, p).norm() / LocalScale(m, p);
      EXPECT_LE(std::fabs(g.trace()), kTolAnalytic * (g.norm() + floor)) << p.transpose();
      EXPECT_LE((g - g.transpose()).norm(), kTolAnalytic * (g.norm() + floor)) << p.transpose();
      const Eigen::Matrix3d fd = CentralDifferenceOfField(m, p, 1e-5 * LocalScale(m, p));
      EXPECT_LE(std::fabs(fd.trace()), kTolDifference * (fd.norm() + floor)) << p.transpose();
      EXPECT_LE((fd - fd.transpose()).norm(), kTolDifference * (fd.norm() + floor))
          << p.transpose();
    }
  }
}

// B(Rz p) = Rz B(p), gradB -> Rz gradB Rz^T, hessB[i](j,k) -> sum Rz_ia Rz_jb Rz_kc hessB[a](b,c)
// for any rotation Rz about the magnet axis. Both sides are computed independently at different
// points, so agreement is to the rounding of the evaluation: 1e-12 relative for B and gradB
// (plus the |B| / l floor where gradB vanishes, at the centre), 1e-10 for hessB, whose closed form
// just outside the axis-series switch carries ~3e-11 of rounding (the eps l / rho loss).
TEST(CylinderField, RotatesWithRotationsAboutTheAxis) {
  constexpr double kTol = 1e-12;
  constexpr double kTolHessian = 1e-10;
  for (const Eigen::Vector3d& p : DerivativePoints(kPaperEpm)) {
    for (double angle : {0.3, 1.7, -2.4}) {
      const Eigen::Matrix3d Rz = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      Eigen::Vector3d B0, B1;
      Eigen::Matrix3d G0, G1;
      Hessian H0, H1;
      CalcCylinderFieldHessian(kPaperEpm, p, &B0, &G0, &H0);
      CalcCylinderFieldHessian(kPaperEpm, Rz * p, &B1, &G1, &H1);
      const double l = LocalScale(kPaperEpm, p);
      EXPECT_LE((B1 - Rz * B0).norm(), kTol * B0.norm()) << p.transpose();
      EXPECT_LE((G1 - Rz * G0 * Rz.transpose()).norm(), kTol * (G0.norm() + B0.norm() / l))
          << p.transpose();
      Hessian rotated;
      for (int i = 0; i < 3; ++i) {
        rotated[i].setZero();
        for (int a = 0; a < 3; ++a) rotated[i] += Rz(i, a) * (Rz * H0[a] * Rz.transpose());
      }
      Hessian diff;
      for (int i = 0; i < 3; ++i) diff[i] = H1[i] - rotated[i];
      EXPECT_LE(HessianNorm(diff), kTolHessian * (HessianNorm(H0) + B0.norm() / (l * l)))
          << p.transpose();
    }
  }
}

// Mirror symmetry of the magnet in its mid-plane: B_z(x, y, -z) = B_z, B_xy(-z) = -B_xy.
TEST(CylinderField, MirrorSymmetricInTheMidPlane) {
  for (const Eigen::Vector3d& p : DerivativePoints(kUnit)) {
    const Eigen::Vector3d up = CalcCylinderField(kUnit, p);
    const Eigen::Vector3d down = CalcCylinderField(kUnit, Eigen::Vector3d(p.x(), p.y(), -p.z()));
    EXPECT_NEAR(up.z(), down.z(), 1e-14 * up.norm());
    EXPECT_NEAR(up.x(), -down.x(), 1e-14 * up.norm());
    EXPECT_NEAR(up.y(), -down.y(), 1e-14 * up.norm());
  }
}

// The branches meet without a visible step. Each pair straddles a switch by +-1e-9 of its radius;
// the field's own change over that step is removed with the next derivative (B0 + gradB0 dp,
// gradB0 + hessB0 dp), leaving O(dp^2) ~ 1e-18 and the branch errors (~1e-12): 1e-10 relative for B
// and gradB. hessB is compared directly: its change over the step is ~5 * 2e-9, so 3e-8.
TEST(CylinderField, BranchesAgreeAtTheirSwitches) {
  constexpr double kTol = 1e-10;
  constexpr double kTolHessian = 3e-8;
  for (const CylinderMagnet& m : {kUnit, kPaperEpm, kDisk, kRod}) {
    const double R = m.radius, b = 0.5 * m.length;
    const double z = 0.3 * b;
    const double rs = cylinder_internal::kAxisSeriesRatio * std::hypot(R, std::fabs(z) - b);
    const double rf = cylinder_internal::kFarFieldRatio * std::hypot(R, b);
    const std::pair<Eigen::Vector3d, Eigen::Vector3d> pairs[] = {
        {Cyl(rs * (1 - 1e-9), 0.4, z), Cyl(rs * (1 + 1e-9), 0.4, z)},
        {rf * (1 - 1e-9) * Eigen::Vector3d(0.6, 0, 0.8), rf * (1 + 1e-9) * Eigen::Vector3d(0.6, 0, 0.8)},
        {rf * (1 - 1e-9) * Eigen::Vector3d(0, 0.02, 1).normalized(),
         rf * (1 + 1e-9) * Eigen::Vector3d(0, 0.02, 1).normalized()},
    };
    for (const auto& pr : pairs) {
      Eigen::Vector3d B0, B1;
      Eigen::Matrix3d G0, G1;
      Hessian H0, H1;
      CalcCylinderFieldHessian(m, pr.first, &B0, &G0, &H0);
      CalcCylinderFieldHessian(m, pr.second, &B1, &G1, &H1);
      const Eigen::Vector3d dp = pr.second - pr.first;
      Eigen::Matrix3d G_predicted = G0;
      for (int i = 0; i < 3; ++i) G_predicted.row(i) += (H0[i] * dp).transpose();
      EXPECT_LT((B1 - (B0 + G0 * dp)).norm(), kTol * B0.norm()) << pr.first.transpose();
      EXPECT_LT((G1 - G_predicted).norm(), kTol * G0.norm()) << pr.first.transpose();
      Hessian diff;
      for (int i = 0; i < 3; ++i) diff[i] = H1[i] - H0[i];
      EXPECT_LT(HessianNorm(diff), kTolHessian * HessianNorm(H0)) << pr.first.transpose();
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Where the field is not defined

TEST(CylinderField, UndefinedOnEdgeRingsAndForNonFiniteInput) {
  const CylinderMagnet& m = kPaperEpm;
  const double R = m.radius, b = 0.5 * m.length;
  for (double phi : {0.0, 1.0, 2.5, -2.0}) {
    for (double side : {-1.0, 1.0}) {
      const Eigen::Vector3d edge = Cyl(R, phi, side * b);
      EXPECT_FALSE(IsFieldDefined(m, edge));
      EXPECT_FALSE(IsFieldDefined(m, edge + Eigen::Vector3d(1e-13 * R, 0, -5e-14 * R)));
      EXPECT_TRUE(IsFieldDefined(m, edge + Eigen::Vector3d(0, 0, 1e-10 * R)));
      EXPECT_TRUE(CalcCylinderField(m, edge).hasNaN());
      Eigen::Vector3d B;
      Eigen::Matrix3d gradB;
      Hessian hessB;
      CalcCylinderFieldHessian(m, edge, &B, &gradB, &hessB);
      EXPECT_TRUE(B.hasNaN() && gradB.hasNaN() && hessB[1].hasNaN());
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(nan, 0, 0.1), Eigen::Vector3d(0, 0, inf),
                                   Eigen::Vector3d(0.1, -inf, 0)}) {
    EXPECT_FALSE(IsFieldDefined(m, p));
    EXPECT_TRUE(CalcCylinderField(m, p).hasNaN());
    EXPECT_TRUE(CalcCylinderFieldGradient(m, p).hasNaN());
  }
  EXPECT_FALSE(IsFieldDefined(CylinderMagnet{-0.01, 0.02, 1.0}, Eigen::Vector3d(0, 0, 0.1)));
  EXPECT_FALSE(IsFieldDefined(CylinderMagnet{0.01, 0.02, nan}, Eigen::Vector3d(0, 0, 0.1)));
  // Everywhere else (the wall at rho = R, the end faces, the axis, far away) it is defined.
  EXPECT_TRUE(IsFieldDefined(m, Cyl(R, 0.3, 0.2 * b)));
  EXPECT_TRUE(IsFieldDefined(m, Cyl(0.5 * R, 0.3, b)));
  EXPECT_TRUE(IsFieldDefined(m, Eigen::Vector3d(0, 0, 0)));
  EXPECT_TRUE(IsFieldDefined(m, Eigen::Vector3d(1e6, 0, 0)));
}

}  // namespace
}  // namespace capsim::magnetics
