// Tests of the point-dipole field and its derivatives (magnetics/dipole_field.h).
#include "magnetics/dipole_field.h"

#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "magnetics/cylinder_magnet.h"

namespace capsim::magnetics {
namespace {

using Hessian = std::array<Eigen::Matrix3d, 3>;

double HessianNorm(const Hessian& h) {
  return std::sqrt(h[0].squaredNorm() + h[1].squaredNorm() + h[2].squaredNorm());
}

// Moments and points that include the axis of m, its equatorial plane and oblique directions.
struct Case {
  Eigen::Vector3d m;
  Eigen::Vector3d p;
};
std::vector<Case> Cases() {
  return {
      {{0, 0, 970.114189}, {0, 0, 0.1}},      // on the axis
      {{0, 0, 970.114189}, {0.08, 0.06, 0}},  // equatorial plane
      {{1.2, -0.4, 0.7}, {0.03, 0.02, -0.05}},
      {{-3, 2, 1}, {-0.2, 0.5, 0.3}},
      {{0, 1.269337, 0}, {1e-3, 2e-3, -4e-3}},
  };
}

// On the axis B = mu0 2 m / (4 pi z^3), in the equatorial plane B = -mu0 m / (4 pi r^3).
TEST(DipoleField, AxisAndEquatorTextbookValues) {
  const Eigen::Vector3d m(0, 0, 2.5);
  const double k = kMu0 / (4 * kPi);
  for (double r : {0.01, 0.3, 4.0}) {
    EXPECT_LT((CalcDipoleField(m, Eigen::Vector3d(0, 0, r)) - 2 * k * m / (r * r * r)).norm(),
              1e-15 * 2 * k * m.norm() / (r * r * r));
    EXPECT_LT((CalcDipoleField(m, Eigen::Vector3d(0, -r, 0)) + k * m / (r * r * r)).norm(),
              1e-15 * k * m.norm() / (r * r * r));
  }
}

// Central differences with h = 1e-5 |p|: truncation ~ (h/|p|)^2 ~ 1e-10, roundoff
// eps / 1e-5 ~ 2e-11, both relative to |gradB| ~ 3 |B| / |p|. 1e-8 leaves a margin of ~100.
TEST(DipoleField, GradientMatchesCentralDifference) {
  constexpr double kTol = 1e-8;
  for (const Case& c : Cases()) {
    const double h = 1e-5 * c.p.norm();
    Eigen::Matrix3d fd;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(j);
      fd.col(j) = (CalcDipoleField(c.m, c.p + e) - CalcDipoleField(c.m, c.p - e)) / (2 * h);
    }
    const Eigen::Matrix3d g = CalcDipoleFieldGradient(c.m, c.p);
    EXPECT_LT((g - fd).norm(), kTol * g.norm()) << c.p.transpose();
  }
}

// Same budget, differences of the analytic gradient.
TEST(DipoleField, HessianMatchesCentralDifferenceOfGradient) {
  constexpr double kTol = 1e-8;
  for (const Case& c : Cases()) {
    const double h = 1e-5 * c.p.norm();
    Hessian fd;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(k);
      const Eigen::Matrix3d dg =
          (CalcDipoleFieldGradient(c.m, c.p + e) - CalcDipoleFieldGradient(c.m, c.p - e)) / (2 * h);
      for (int i = 0; i < 3; ++i) fd[i].col(k) = dg.row(i).transpose();
    }
    const Hessian hess = CalcDipoleFieldHessian(c.m, c.p);
    Hessian diff;
    for (int i = 0; i < 3; ++i) diff[i] = hess[i] - fd[i];
    EXPECT_LT(HessianNorm(diff), kTol * HessianNorm(hess)) << c.p.transpose();
  }
}

// B = grad of a harmonic potential off the origin: gradB symmetric and traceless, hessB symmetric
// in all three indices and traceless in each pair. Rounding only: 1e-14 relative.
TEST(DipoleField, DerivativesAreSymmetricAndTraceless) {
  constexpr double kTol = 1e-14;
  for (const Case& c : Cases()) {
    const Eigen::Matrix3d g = CalcDipoleFieldGradient(c.m, c.p);
    EXPECT_LT((g - g.transpose()).norm(), kTol * g.norm());
    EXPECT_LT(std::fabs(g.trace()), kTol * g.norm());
    const Hessian h = CalcDipoleFieldHessian(c.m, c.p);
    const double n = HessianNorm(h);
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT((h[i] - h[i].transpose()).norm(), kTol * n);
      EXPECT_LT(std::fabs(h[i].trace()), kTol * n);
      for (int j = 0; j < 3; ++j) {
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(h[i](j, k), h[j](i, k), kTol * n);
      }
    }
  }
}

// Rotating m and p together rotates B, gradB -> R gradB R^T, hessB likewise (round trip of the
// frame change). 1e-13 relative: rounding of the two evaluations and of the rotation.
TEST(DipoleField, RotatesWithTheConfiguration) {
  constexpr double kTol = 1e-13;
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  for (const Case& c : Cases()) {
    const Eigen::Vector3d B = CalcDipoleField(c.m, c.p);
    EXPECT_LT((CalcDipoleField(R * c.m, R * c.p) - R * B).norm(), kTol * B.norm());
    const Eigen::Matrix3d g = CalcDipoleFieldGradient(c.m, c.p);
    EXPECT_LT((CalcDipoleFieldGradient(R * c.m, R * c.p) - R * g * R.transpose()).norm(),
              kTol * g.norm());
    const Hessian h = CalcDipoleFieldHessian(c.m, c.p);
    const Hessian hr = CalcDipoleFieldHessian(R * c.m, R * c.p);
    Hessian diff;
    for (int i = 0; i < 3; ++i) {
      Eigen::Matrix3d want = Eigen::Matrix3d::Zero();
      for (int a = 0; a < 3; ++a) want += R(i, a) * (R * h[a] * R.transpose());
      diff[i] = hr[i] - want;
    }
    EXPECT_LT(HessianNorm(diff), kTol * HessianNorm(h));
  }
}

// The field scales as m / r^3: doubling r divides B by 8, gradB by 16, hessB by 32 (exact powers
// of two, so equality to rounding).
TEST(DipoleField, ScalesWithInverseCubeOfDistance) {
  for (const Case& c : Cases()) {
    EXPECT_LT((CalcDipoleField(c.m, 2 * c.p) * 8 - CalcDipoleField(c.m, c.p)).norm(),
              1e-15 * CalcDipoleField(c.m, c.p).norm());
    EXPECT_LT((CalcDipoleFieldGradient(c.m, 2 * c.p) * 16 - CalcDipoleFieldGradient(c.m, c.p)).norm(),
              1e-15 * CalcDipoleFieldGradient(c.m, c.p).norm());
  }
}

}  // namespace
}  // namespace capsim::magnetics
