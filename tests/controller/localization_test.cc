// Field localization: dipole inversion round trips, both solvers against ground truth over the
// paper's workspace, hemisphere resolution, and a status for every degenerate input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "controller/dipole_inversion.h"
#include "controller/field_localization.h"
#include "magnetics/cylinder_field.h"
#include "magnetics/dipole_field.h"
#include "magnetics/field_map.h"

namespace capsim::controller {
namespace {

using magnetics::kPaperEpm;
using ::testing::HasSubstr;

// 1 mm map of the paper's EPM over [0, 0.25] x [0, 0.25] m, shared by the map tests.
const magnetics::FieldMap& EpmMap() {
  static const magnetics::FieldMap map = [] {
    magnetics::FieldMap m;
    std::string error;
    EXPECT_TRUE(magnetics::BuildFieldMap(kPaperEpm, {0.25, 0.25, 0.001}, &m, &error)) << error;
    return m;
  }();
  return map;
}

Eigen::Matrix3d RandomRotation(std::mt19937_64* rng) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Quaterniond q(n(*rng), n(*rng), n(*rng), n(*rng));
  return q.normalized().toRotationMatrix();
}

// What the sensor at p_EoQ_E reads, in a capsule frame of orientation R_EC.
FieldSample SampleAt(const magnetics::CylinderMagnet& epm, const Eigen::Vector3d& p_EoQ_E,
                     const Eigen::Matrix3d& R_EC, const Eigen::Vector3d& side_E) {
  FieldSample s;
  s.R_EC = R_EC;
  s.B_C = R_EC.transpose() * magnetics::CalcCylinderField(epm, p_EoQ_E);
  s.side_E = side_E;
  return s;
}

// The paper's workspace under the EPM: capsule 60-200 mm below the EPM centre (its face is 50.8 mm
// below), up to 120 mm to the side, every azimuth. E frame with Ez up; the capsule is in z < 0.
// The odd offsets keep (rho, |z|) off the map's 1 mm nodes, where its interpolant would be exact.
std::vector<Eigen::Vector3d> WorkspaceGrid() {
  std::vector<Eigen::Vector3d> points;
  for (double depth : {0.06, 0.08, 0.1, 0.13, 0.16, 0.2}) {
    for (double lateral : {0.0, 0.01, 0.03, 0.06, 0.09, 0.12}) {
      for (double phi : {0.0, 0.9, 2.3, 3.9, 5.4}) {
        const double rho = lateral == 0 ? 0 : lateral + 0.000613;
        points.emplace_back(rho * std::cos(phi), rho * std::sin(phi), -(depth + 0.000347));
        if (lateral == 0) break;
      }
    }
  }
  return points;
}

// ---- dipole inversion -------------------------------------------------------------------------

// The closed form is exact for a point dipole: the round trip field -> position is limited only by
// rounding through cbrt and sqrt, ~1e-15 relative; 1e-12 of r leaves room for the conditioning
// near the axis and mid-plane (both included) yet fails any wrong root or sign.
TEST(DipoleInversion, RecoversThePointOfAPointDipole) {
  const double m = 970.114189;  // A m^2, the paper's EPM
  const Eigen::Vector3d m_E(0, 0, m);
  std::vector<Eigen::Vector2d> points = {{0, 0.1},     {0.1, 0},    {1e-9, 0.2}, {0.2, 1e-9},
                                         {0.05, 0.05}, {0.3, 0.01}, {0.01, 0.3}, {2.0, 3.0}};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 0.4);
  for (int k = 0; k < 200; ++k) points.emplace_back(u(rng), u(rng) + 1e-3);
  for (const Eigen::Vector2d& x : points) {
    const Eigen::Vector3d B = magnetics::CalcDipoleField(m_E, Eigen::Vector3d(x[0], 0, x[1]));
    double rho = -1, z = -1;
    ASSERT_TRUE(InvertDipoleFieldRhoZ(m, B.x(), B.z(), &rho, &z));
    const double tol = 1e-12 * x.norm();
    EXPECT_NEAR(rho, x[0], tol) << x.transpose();
    EXPECT_NEAR(z, x[1], tol) << x.transpose();
  }
}

TEST(DipoleInversion, RejectsZeroNegativeOrNonFiniteInput) {
  double rho = 7, z = 7;
  EXPECT_FALSE(InvertDipoleFieldRhoZ(970, 0, 0, &rho, &z));
  EXPECT_FALSE(InvertDipoleFieldRhoZ(-970, 0.01, 0.01, &rho, &z));
  EXPECT_FALSE(InvertDipoleFieldRhoZ(970, -0.01, 0.01, &rho, &z));
  EXPECT_FALSE(InvertDipoleFieldRhoZ(970, std::nan(""), 0.01, &rho, &z));
  EXPECT_FALSE(InvertDipoleFieldRhoZ(970, 0.01, INFINITY, &rho, &z));
  EXPECT_EQ(rho, 7);
  EXPECT_EQ(z, 7);
}

// The quadrant search assumes B_rho >= 0 for z >= 0 outside the magnet (field-localization.h).
// Checked on a 2 mm grid over the map's whole quadrant outside the EPM.
TEST(FieldLocalization, RadialFieldIsNonNegativeAboveTheMidPlaneOutsideTheMagnet) {
  int checked = 0;
  for (double z = 0; z <= 0.25; z += 0.002) {
    for (double rho = 0; rho <= 0.25; rho += 0.002) {
      const bool outside = rho > kPaperEpm.radius + 1e-4 || z > 0.5 * kPaperEpm.length + 1e-4;
      if (!outside) continue;
      EXPECT_GE(magnetics::CalcCylinderFieldRhoZ(kPaperEpm, rho, z)[0], 0) << rho << " " << z;
      ++checked;
    }
  }
  EXPECT_GT(checked, 14000);
}

// ---- both solvers against ground truth --------------------------------------------------------

// Noise-free, the exact solver converges to the root of the exact model: Newton stops when its
// step is below 1e-9 m, and its quadratic convergence leaves far less. 1e-8 m is the tolerance;
// the required accuracy is 0.5 mm.
TEST(FieldLocalization, DipoleInversionPlusNewtonIsExactOverTheWorkspace) {
  std::mt19937_64 rng(11);
  const LocalizationConfig config;
  double worst = 0;
  int worst_iterations = 0;
  for (const Eigen::Vector3d& p : WorkspaceGrid()) {
    const LocalizationResult r = LocalizeByDipoleInversion(
        kPaperEpm, config, SampleAt(kPaperEpm, p, RandomRotation(&rng), -Eigen::Vector3d::UnitZ()));
    ASSERT_EQ(r.status, LocalizationStatus::kOk) << p.transpose() << ": " << r.message;
    EXPECT_LT((r.p_EoQ_E - p).norm(), 1e-8) << p.transpose();
    worst = std::fmax(worst, (r.p_EoQ_E - p).norm());
    worst_iterations = std::max(worst_iterations, r.iterations);
  }
  std::printf("exact solver: worst position error %.3e m, at most %d Newton iterations\n", worst,
              worst_iterations);
}

// Against the 1 mm map, the estimate is the root of the interpolant, off the true point by the map
// error over the field's relative gradient: ~1e-7 relative (field_map_test) times r/3 ~ 1e-8 m.
// 1e-6 m allows 100x; the required accuracy is 0.5 mm.
TEST(FieldLocalization, MapSearchPlusNewtonIsAccurateOverTheWorkspace) {
  std::mt19937_64 rng(12);
  const LocalizationConfig config;
  double worst = 0;
  for (const Eigen::Vector3d& p : WorkspaceGrid()) {
    const LocalizationResult r = LocalizeOnFieldMap(
        EpmMap(), config, SampleAt(kPaperEpm, p, RandomRotation(&rng), -Eigen::Vector3d::UnitZ()));
    ASSERT_EQ(r.status, LocalizationStatus::kOk) << p.transpose() << ": " << r.message;
    EXPECT_LT((r.p_EoQ_E - p).norm(), 1e-6) << p.transpose();
    worst = std::fmax(worst, (r.p_EoQ_E - p).norm());
  }
  std::printf("map solver: worst position error %.3e m\n", worst);
}

// B(-p) = B(p): only the side vector tells the two apart, whatever the EPM's pose.
TEST(FieldLocalization, SideVectorResolvesThePointReflection) {
  std::mt19937_64 rng(13);
  const LocalizationConfig config;
  const Eigen::Vector3d p(0.04, -0.07, 0.09);  // above the EPM this time
  const Eigen::Matrix3d R_EC = RandomRotation(&rng);
  for (const Eigen::Vector3d& side : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.5, -1, 0.2)}) {
    FieldSample s = SampleAt(kPaperEpm, p, R_EC, side);
    LocalizationResult r = LocalizeByDipoleInversion(kPaperEpm, config, s);
    ASSERT_EQ(r.status, LocalizationStatus::kOk) << r.message;
    EXPECT_LT((r.p_EoQ_E - p).norm(), 1e-8);
    s.side_E = -side;
    r = LocalizeByDipoleInversion(kPaperEpm, config, s);
    EXPECT_LT((r.p_EoQ_E + p).norm(), 1e-8);
    r = LocalizeOnFieldMap(EpmMap(), config, s);
    EXPECT_LT((r.p_EoQ_E + p).norm(), 1e-6);
  }
}

// Br < 0 reverses B everywhere; the solvers must undo that, not mirror the answer.
TEST(FieldLocalization, HandlesAReversedMagnet) {
  magnetics::CylinderMagnet reversed = kPaperEpm;
  reversed.remanence = -kPaperEpm.remanence;
  const Eigen::Vector3d p(-0.03, 0.05, -0.11);
  const LocalizationResult r = LocalizeByDipoleInversion(
      reversed, LocalizationConfig(),
      SampleAt(reversed, p, Eigen::Matrix3d::Identity(), -Eigen::Vector3d::UnitZ()));
  ASSERT_EQ(r.status, LocalizationStatus::kOk) << r.message;
  EXPECT_LT((r.p_EoQ_E - p).norm(), 1e-8);
  magnetics::FieldMap map;
  std::string error;
  ASSERT_TRUE(magnetics::BuildFieldMap(reversed, {0.2, 0.2, 0.002}, &map, &error)) << error;
  const LocalizationResult rm = LocalizeOnFieldMap(
      map, LocalizationConfig(),
      SampleAt(reversed, p, Eigen::Matrix3d::Identity(), -Eigen::Vector3d::UnitZ()));
  ASSERT_EQ(rm.status, LocalizationStatus::kOk) << rm.message;
  EXPECT_LT((rm.p_EoQ_E - p).norm(), 1e-5);
}

// ---- degenerate input --------------------------------------------------------------------------

TEST(FieldLocalization, NonFiniteSampleIsReportedWithoutEstimate) {
  const LocalizationConfig config;
  FieldSample s = SampleAt(kPaperEpm, {0, 0, -0.1}, Eigen::Matrix3d::Identity(), {0, 0, -1});
  s.B_C.y() = std::nan("");
  for (const LocalizationResult& r :
       {LocalizeByDipoleInversion(kPaperEpm, config, s), LocalizeOnFieldMap(EpmMap(), config, s)}) {
    EXPECT_EQ(r.status, LocalizationStatus::kNonFiniteInput);
    EXPECT_FALSE(HasEstimate(r.status));
    EXPECT_THAT(r.message, HasSubstr("NaN"));
  }
  s = SampleAt(kPaperEpm, {0, 0, -0.1}, Eigen::Matrix3d::Identity(), {0, 0, -1});
  s.R_EC(1, 2) = INFINITY;
  EXPECT_EQ(LocalizeByDipoleInversion(kPaperEpm, config, s).status,
            LocalizationStatus::kNonFiniteInput);
}

TEST(FieldLocalization, SaturatedSensorIsReported) {
  LocalizationConfig config;
  config.sensor_range = 0.1;  // T; the field at 60 mm on the axis is 0.54 T
  const FieldSample s = SampleAt(kPaperEpm, {0, 0, -0.06}, Eigen::Matrix3d::Identity(), {0, 0, -1});
  EXPECT_EQ(LocalizeByDipoleInversion(kPaperEpm, config, s).status, LocalizationStatus::kSaturated);
  EXPECT_EQ(LocalizeOnFieldMap(EpmMap(), config, s).status, LocalizationStatus::kSaturated);
  // 200 mm away the field (~25 mT) is within range
  const FieldSample far =
      SampleAt(kPaperEpm, {0, 0, -0.2}, Eigen::Matrix3d::Identity(), {0, 0, -1});
  EXPECT_EQ(LocalizeByDipoleInversion(kPaperEpm, config, far).status, LocalizationStatus::kOk);
}

TEST(FieldLocalization, WeakFieldIsReported) {
  LocalizationConfig config;
  config.min_field = 1e-3;  // T; at 1 m the EPM gives ~0.2 mT
  const FieldSample s =
      SampleAt(kPaperEpm, {0.3, 0.2, -0.9}, Eigen::Matrix3d::Identity(), {0, 0, -1});
  EXPECT_EQ(LocalizeByDipoleInversion(kPaperEpm, config, s).status, LocalizationStatus::kWeakField);
  EXPECT_EQ(LocalizeOnFieldMap(EpmMap(), config, s).status, LocalizationStatus::kWeakField);
  FieldSample zero = s;
  zero.B_C.setZero();
  config.min_field = 0;
  EXPECT_EQ(LocalizeByDipoleInversion(kPaperEpm, config, zero).status,
            LocalizationStatus::kWeakField);
}

// A field weaker than anywhere on the map (the point is beyond its 0.25 m) matches no map point;
// the exact solver, which has no such limit, still localizes it.
TEST(FieldLocalization, FieldFromBeyondTheMapIsOutsideMap) {
  const LocalizationConfig config;
  const Eigen::Vector3d p(0.2, 0.1, -0.3);
  const FieldSample s = SampleAt(kPaperEpm, p, Eigen::Matrix3d::Identity(), {0, 0, -1});
  const LocalizationResult r = LocalizeOnFieldMap(EpmMap(), config, s);
  EXPECT_EQ(r.status, LocalizationStatus::kOutsideMap);
  EXPECT_FALSE(HasEstimate(r.status));
  const LocalizationResult e = LocalizeByDipoleInversion(kPaperEpm, config, s);
  ASSERT_EQ(e.status, LocalizationStatus::kOk) << e.message;
  EXPECT_LT((e.p_EoQ_E - p).norm(), 1e-8);
  EXPECT_EQ(LocalizeOnFieldMap(magnetics::FieldMap(), config, s).status,
            LocalizationStatus::kOutsideMap);
}

// In the mid-plane b_rho = 0: rho and |z| are still found, the azimuth is not; flagged, with the
// distance right. With sensor noise the flag extends to a band around the plane.
TEST(FieldLocalization, MidPlaneIsFlaggedAsSingular) {
  LocalizationConfig config;
  const Eigen::Vector3d p(0.06, 0.08, 0);  // rho = 0.1 m
  const FieldSample s = SampleAt(kPaperEpm, p, Eigen::Matrix3d::Identity(), {0, 0, -1});
  for (const LocalizationResult& r :
       {LocalizeByDipoleInversion(kPaperEpm, config, s), LocalizeOnFieldMap(EpmMap(), config, s)}) {
    EXPECT_EQ(r.status, LocalizationStatus::kSingularPlane) << r.message;
    EXPECT_TRUE(HasEstimate(r.status));
    EXPECT_NEAR(r.rho, 0.1, 1e-6);
    EXPECT_NEAR(r.z_abs, 0, 1e-6);
  }
  // 2 mm below the plane: b_rho ~ 2.5 mT; with 0.1 mT noise the azimuth error is ~0.04 rad, 4 mm
  config.field_noise = 1e-4;
  const FieldSample near =
      SampleAt(kPaperEpm, {0.06, 0.08, -0.002}, Eigen::Matrix3d::Identity(), {0, 0, -1});
  EXPECT_EQ(LocalizeByDipoleInversion(kPaperEpm, config, near).status,
            LocalizationStatus::kSingularPlane);
  // 30 mm below it is fine
  const FieldSample clear =
      SampleAt(kPaperEpm, {0.06, 0.08, -0.03}, Eigen::Matrix3d::Identity(), {0, 0, -1});
  EXPECT_EQ(LocalizeByDipoleInversion(kPaperEpm, config, clear).status, LocalizationStatus::kOk);
}

// On the axis b_rho = 0 too, but rho = 0 so the azimuth does not matter: not flagged.
TEST(FieldLocalization, AxisIsNotSingular) {
  const FieldSample s = SampleAt(kPaperEpm, {0, 0, -0.12}, Eigen::Matrix3d::Identity(), {0, 0, -1});
  const LocalizationResult r = LocalizeByDipoleInversion(kPaperEpm, LocalizationConfig(), s);
  EXPECT_EQ(r.status, LocalizationStatus::kOk) << r.message;
  EXPECT_LT((r.p_EoQ_E - Eigen::Vector3d(0, 0, -0.12)).norm(), 1e-8);
}

TEST(FieldLocalization, ConfigValidationNamesTheField) {
  std::string error;
  EXPECT_TRUE(LocalizationConfig().IsValid(&error));
  EXPECT_EQ(error, "");
  LocalizationConfig c;
  c.min_field = -1;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("min_field"));
  c = LocalizationConfig();
  c.max_newton_iterations = 0;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("max_newton_iterations"));
  c = LocalizationConfig();
  c.field_noise = std::nan("");
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("field_noise"));
}

}  // namespace
}  // namespace capsim::controller
