// Capsule estimator: noise-free accuracy over the experiments' workspace for both localization
// methods, the joint solve's derivatives against central differences, convergence from unknown
// initial orientations, and a status for every degenerate input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>

#include "controller/capsule_estimator.h"
#include "tests/controller/estimator_test_util.h"

namespace capsim::controller {
namespace {

using test::AngleBetween;
using test::CapsuleOrientation;
using test::EpmPose;
using test::MakeEstimatorParams;
using test::SynthesizeFrame;

constexpr double kDt = 0.01;  // s, the paper's 100 Hz

struct Truth {
  Eigen::Vector3d p_WC;
  Eigen::Matrix3d R_WC;
  Eigen::Isometry3d X_WE;
};

// Runs `samples` frames of a capsule at rest; returns the last estimate.
CapsuleEstimate RunStatic(CapsuleEstimator* est, const Truth& t, int samples, double t0 = 0) {
  CapsuleEstimate last;
  for (int i = 0; i < samples; ++i) {
    last = est->Step(SynthesizeFrame(est->params(), t0 + i * kDt, t.p_WC, t.R_WC, t.X_WE), t.X_WE);
  }
  return last;
}

// The experiments' workspace: the EPM 70-130 mm above the capsule (line/sine scenes: 100 mm), the
// capsule up to 20 mm from directly below it along and across the path, its heading up to 30 deg
// from the field's direction, path headings 0 and 60 deg (the sine turns up to 60 deg).
std::vector<Truth> WorkspaceGrid() {
  std::vector<Truth> grid;
  for (double path_yaw : {0.0, M_PI / 3}) {
    for (double height : {0.07, 0.1, 0.13}) {
      for (double dx : {-0.02, 0.0, 0.02}) {
        for (double dy : {-0.02, 0.0, 0.02}) {
          for (double dyaw : {-0.5, 0.0, 0.5}) {
            Truth t;
            t.p_WC = Eigen::Vector3d(0.4, 0.0, 0.02);
            t.X_WE = EpmPose(t.p_WC + Eigen::Vector3d(dx, dy, height), path_yaw);
            t.R_WC = CapsuleOrientation(path_yaw + dyaw, 0.3);
            grid.push_back(t);
          }
        }
      }
    }
  }
  return grid;
}

// The required accuracy: 0.5 mm and 0.5 deg, noise-free. The map method's 1 mm bicubic map
// interpolates the field to ~1e-5 relative (magnetics/field_map_error.h), i.e. ~10 um in position.
constexpr double kMaxPositionError = 0.5e-3;
constexpr double kMaxHeadingError = 0.5 * M_PI / 180;

void ExpectAccurateOnGrid(LocalizationMethod method, double* worst_p, double* worst_h) {
  CapsuleEstimator est(MakeEstimatorParams(method));
  ASSERT_TRUE(est.ok()) << est.error();
  *worst_p = *worst_h = 0;
  for (const Truth& t : WorkspaceGrid()) {
    est.Reset();
    // 0.5 s at rest: the yaw is solved on the first sample and the filter starts there
    const CapsuleEstimate e = RunStatic(&est, t, 50);
    ASSERT_EQ(e.status, EstimatorStatus::kOk) << e.message << " at " << t.X_WE.translation().transpose();
    const double dp = (e.pose.p_c - t.p_WC).norm();
    const double dh = AngleBetween(e.pose.h_c, t.R_WC.col(2));
    *worst_p = std::max(*worst_p, dp);
    *worst_h = std::max(*worst_h, dh);
    EXPECT_LT(dp, kMaxPositionError) << "EPM at " << t.X_WE.translation().transpose();
    EXPECT_LT(dh, kMaxHeadingError) << "EPM at " << t.X_WE.translation().transpose();
  }
}

TEST(CapsuleEstimator, NoiseFreeDipoleInversionIsAccurateOverTheWorkspace) {
  double p, h;
  ExpectAccurateOnGrid(LocalizationMethod::kDipoleInversion, &p, &h);
  RecordProperty("worst_position_error_m", std::to_string(p));
  std::printf("dipole-inversion: worst position error %.3g mm, heading %.3g deg\n", p * 1e3,
              h * 180 / M_PI);
}

TEST(CapsuleEstimator, NoiseFreeFieldMapIsAccurateOverTheWorkspace) {
  double p, h;
  ExpectAccurateOnGrid(LocalizationMethod::kFieldMap, &p, &h);
  std::printf("field-map: worst position error %.3g mm, heading %.3g deg\n", p * 1e3,
              h * 180 / M_PI);
}

// Central differences, h = 1e-6 m (position) and 1e-6 rad (yaw), with |B| ~ 0.1 T and curvature
// ~|B| / r^2 ~ 10 T/m^2 at r ~ 0.1 m: truncation ~h^2 |B'''| ~ 1e-9 T/m against entries of ~1 T/m;
// 1e-5 relative to the largest entry leaves margin for the map's bicubic interpolant (C1: its
// derivative is exact inside a cell, the test points avoid nodes).
TEST(CapsuleEstimator, JointJacobianMatchesCentralDifferences) {
  for (LocalizationMethod method :
       {LocalizationMethod::kDipoleInversion, LocalizationMethod::kFieldMap}) {
    CapsuleEstimator est(MakeEstimatorParams(method));
    ASSERT_TRUE(est.ok()) << est.error();
    const Eigen::Isometry3d X_WE = EpmPose(Eigen::Vector3d(0.4003, 0.0107, 0.1213), 0.4);
    const Eigen::Matrix3d R_EW = X_WE.linear().transpose();
    const Eigen::Matrix3d R_WC = CapsuleOrientation(0.3, 0.2);
    const std::array<Eigen::Vector3d, 2> b_C = {Eigen::Vector3d(0.01, -0.02, 0.07),
                                                Eigen::Vector3d(-0.005, 0.03, 0.06)};
    const Eigen::Vector3d p(0.0913, 0.0121, -0.0077);
    const double psi = 0.05;
    Eigen::Matrix<double, 6, 1> r, rp, rm;
    Eigen::Matrix<double, 6, 4> J, J_fd;
    ASSERT_TRUE(est.EvalJointResidual(R_EW, R_WC, b_C, p, psi, &r, &J));
    const double h = 1e-6;
    for (int j = 0; j < 4; ++j) {
      Eigen::Vector3d dp = Eigen::Vector3d::Zero();
      double dpsi = 0;
      (j < 3 ? dp[j] : dpsi) = h;
      ASSERT_TRUE(est.EvalJointResidual(R_EW, R_WC, b_C, p + dp, psi + dpsi, &rp, nullptr));
      ASSERT_TRUE(est.EvalJointResidual(R_EW, R_WC, b_C, p - dp, psi - dpsi, &rm, nullptr));
      J_fd.col(j) = (rp - rm) / (2 * h);
    }
    EXPECT_LT((J - J_fd).cwiseAbs().maxCoeff(), 1e-5 * J.cwiseAbs().maxCoeff())
        << LocalizationMethodName(method) << "\n" << J << "\n\n" << J_fd;
  }
}

// The map's Cartesian field and gradient against the exact model (the map is a 1 mm bicubic:
// ~1e-5 relative in B, ~1e-3 in its gradient) and against its own central differences.
TEST(CapsuleEstimator, MapFieldAndGradientMatchExactModelAndDifferences) {
  magnetics::FieldMap map;
  std::string why;
  ASSERT_TRUE(magnetics::BuildFieldMap(magnetics::kPaperEpm, {0.25, 0.25, 0.001}, &map, &why));
  for (const Eigen::Vector3d& q :
       {Eigen::Vector3d(0.1003, 0.0021, -0.0051), Eigen::Vector3d(-0.0307, 0.0811, 0.0613),
        Eigen::Vector3d(0.0004, -0.0003, -0.1207)}) {
    Eigen::Vector3d B, B_exact, Bp, Bm;
    Eigen::Matrix3d G, G_exact, G_fd, unused;
    ASSERT_TRUE(CalcMapFieldAndGradient(map, q, &B, &G));
    magnetics::CalcCylinderFieldAndGradient(magnetics::kPaperEpm, q, &B_exact, &G_exact);
    EXPECT_LT((B - B_exact).norm(), 1e-4 * B_exact.norm()) << q.transpose();
    EXPECT_LT((G - G_exact).norm(), 1e-2 * G_exact.norm()) << q.transpose();
    const double h = 1e-6;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d d = h * Eigen::Vector3d::Unit(j);
      ASSERT_TRUE(CalcMapFieldAndGradient(map, q + d, &Bp, &unused));
      ASSERT_TRUE(CalcMapFieldAndGradient(map, q - d, &Bm, &unused));
      G_fd.col(j) = (Bp - Bm) / (2 * h);
    }
    EXPECT_LT((G - G_fd).norm(), 1e-5 * G.norm()) << q.transpose() << "\n" << G << "\n" << G_fd;
  }
}

// No known initial orientation: the filter starts from random orientations (also upside down)
// and must settle; the TRIAD start is switched off. Bounds as in the grid test.
TEST(CapsuleEstimator, ConvergesFromRandomInitialOrientations) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0, 1);
  Truth t;
  t.p_WC = Eigen::Vector3d(0.4, 0.0, 0.02);
  t.X_WE = EpmPose(t.p_WC + Eigen::Vector3d(0.004, -0.003, 0.1), 0.2);
  t.R_WC = CapsuleOrientation(0.25, -0.4);
  for (int trial = 0; trial < 10; ++trial) {
    CapsuleEstimatorParams params = MakeEstimatorParams(LocalizationMethod::kDipoleInversion);
    params.initialize_from_first_sample = false;
    params.initial_quat_WC = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    CapsuleEstimator est(params);
    const CapsuleEstimate e = RunStatic(&est, t, 2000);  // 20 s
    ASSERT_EQ(e.status, EstimatorStatus::kOk) << "trial " << trial << ": " << e.message;
    EXPECT_LT((e.pose.p_c - t.p_WC).norm(), kMaxPositionError)
        << "trial " << trial << " yaw solved " << e.yaw_solved << " residual "
        << e.relative_residual << " yaw std " << e.yaw_std << " psi " << e.yaw_correction;
    EXPECT_LT(AngleBetween(e.quat_WC * Eigen::Vector3d::UnitX(), t.R_WC.col(0)), kMaxHeadingError)
        << "trial " << trial;
  }
}

Truth NominalTruth() {
  Truth t;
  t.p_WC = Eigen::Vector3d(0.4, 0.0, 0.02);
  t.X_WE = EpmPose(t.p_WC + Eigen::Vector3d(0, 0, 0.1), 0.0);
  t.R_WC = CapsuleOrientation(0.0);
  return t;
}

TEST(CapsuleEstimator, ReportsWeakFieldFarFromTheEpm) {
  CapsuleEstimator est(MakeEstimatorParams(LocalizationMethod::kDipoleInversion));
  Truth t = NominalTruth();
  t.X_WE.translation() += Eigen::Vector3d(0, 0, 0.6);  // 0.7 m: |B| ~ 0.3 mT < 0.5 mT
  EXPECT_EQ(RunStatic(&est, t, 3).status, EstimatorStatus::kWeakField);
}

TEST(CapsuleEstimator, ReportsSaturatedTriplets) {
  CapsuleEstimatorParams params = MakeEstimatorParams(LocalizationMethod::kDipoleInversion);
  CapsuleEstimator est(params);
  const Truth t = NominalTruth();
  EXPECT_EQ(RunStatic(&est, t, 10).status, EstimatorStatus::kOk);
  SensorFrame f = SynthesizeFrame(params, 0.1, t.p_WC, t.R_WC, t.X_WE);
  f.hall_saturated[1] = true;  // the flag from the electronics
  EXPECT_EQ(est.Step(f, t.X_WE).status, EstimatorStatus::kSaturated);
  // a reading at the configured range without the flag
  params.localization.sensor_range = 0.2;
  CapsuleEstimator ranged(params);
  f = SynthesizeFrame(params, 0.0, t.p_WC, t.R_WC, t.X_WE);
  f.B_Hk[0].x() = 0.2;
  EXPECT_EQ(ranged.Step(f, t.X_WE).status, EstimatorStatus::kSaturated);
}

TEST(CapsuleEstimator, ReportsNanSamplesAndTimeGoingBackward) {
  CapsuleEstimatorParams params = MakeEstimatorParams(LocalizationMethod::kDipoleInversion);
  CapsuleEstimator est(params);
  const Truth t = NominalTruth();
  EXPECT_EQ(RunStatic(&est, t, 10).status, EstimatorStatus::kOk);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int which = 0; which < 4; ++which) {
    SensorFrame f = SynthesizeFrame(params, 0.1 + which * kDt, t.p_WC, t.R_WC, t.X_WE);
    if (which == 0) f.B_Hk[0].y() = nan;
    if (which == 1) f.accel_I.z() = nan;
    if (which == 2) f.gyro_I.x() = std::numeric_limits<double>::infinity();
    if (which == 3) f.time = nan;
    EXPECT_EQ(est.Step(f, t.X_WE).status, EstimatorStatus::kInvalidSample) << which;
  }
  Eigen::Isometry3d bad = t.X_WE;
  bad.translation().x() = nan;
  EXPECT_EQ(est.Step(SynthesizeFrame(params, 0.2, t.p_WC, t.R_WC, t.X_WE), bad).status,
            EstimatorStatus::kInvalidSample);
  // the NaNs left no trace: the next good sample is ok, an old time stamp is not
  EXPECT_EQ(est.Step(SynthesizeFrame(params, 0.3, t.p_WC, t.R_WC, t.X_WE), t.X_WE).status,
            EstimatorStatus::kOk);
  EXPECT_EQ(est.Step(SynthesizeFrame(params, 0.3, t.p_WC, t.R_WC, t.X_WE), t.X_WE).status,
            EstimatorStatus::kInvalidSample);
}

// Both triplets in the EPM's mid-plane and directly below its axis, one above the other: the
// capsule pitched so that the triplet offset (16, 0, 12) mm in C points straight down (Cy along
// Wx, the EPM axis). Moving the capsule along the azimuth (Wy) then changes neither triplet's
// distance from the axis to first order, nor the field's direction: the position along Wy is
// unobservable from the field, and the estimator must say so instead of guessing.
TEST(CapsuleEstimator, ReportsTheSingularPlane) {
  CapsuleEstimatorParams params = MakeEstimatorParams(LocalizationMethod::kDipoleInversion);
  params.localization.field_noise = 1e-4;
  Truth t = NominalTruth();
  t.R_WC.col(0) = Eigen::Vector3d(0, 0.6, -0.8);
  t.R_WC.col(1) = Eigen::Vector3d(1, 0, 0);
  t.R_WC.col(2) = Eigen::Vector3d(0, -0.8, -0.6);
  CapsuleEstimator est(params);
  const CapsuleEstimate e = RunStatic(&est, t, 20);
  EXPECT_EQ(e.status, EstimatorStatus::kSingularPlane) << e.message << " std " << e.position_std;
  // 10 mm off the mid-plane the same pose is observable again
  CapsuleEstimator off(params);
  t.X_WE.translation().x() += 0.01;
  const CapsuleEstimate e2 = RunStatic(&off, t, 200);
  EXPECT_EQ(e2.status, EstimatorStatus::kOk) << e2.message << " std " << e2.position_std;
}

TEST(CapsuleEstimator, RejectsInvalidParametersNamingTheField) {
  CapsuleEstimatorParams p = MakeEstimatorParams(LocalizationMethod::kDipoleInversion);
  p.max_position_std = -1;
  CapsuleEstimator est(p);
  EXPECT_FALSE(est.ok());
  EXPECT_NE(est.error().find("max_position_std"), std::string::npos) << est.error();
  EXPECT_EQ(est.Step(SensorFrame{}, Eigen::Isometry3d::Identity()).status,
            EstimatorStatus::kInvalidConfig);
  p = MakeEstimatorParams(LocalizationMethod::kDipoleInversion);
  p.hall[1].p_CH_C = p.hall[0].p_CH_C;
  EXPECT_NE(ValidateCapsuleEstimatorParams(p).find("hall"), std::string::npos);
}

// With white field noise sigma the reported position std must describe the scatter of the
// estimates: the solve is linear to first order, so the empirical std over many samples is within
// 30 % of the reported one (300 samples: the std of a std estimate is ~4 %).
TEST(CapsuleEstimator, ReportedPositionStdDescribesTheScatter) {
  CapsuleEstimatorParams params = MakeEstimatorParams(LocalizationMethod::kDipoleInversion);
  const double sigma = 2e-4;
  params.localization.field_noise = sigma;
  CapsuleEstimator est(params);
  Truth t = NominalTruth();
  t.X_WE.translation() += Eigen::Vector3d(0.003, 0.002, 0);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0, sigma);
  std::vector<Eigen::Vector3d> p;
  double reported = 0;
  for (int i = 0; i < 600; ++i) {
    SensorFrame f = SynthesizeFrame(params, i * kDt, t.p_WC, t.R_WC, t.X_WE);
    for (Eigen::Vector3d& b : f.B_Hk) b += Eigen::Vector3d(n(rng), n(rng), n(rng));
    const CapsuleEstimate& e = est.Step(f, t.X_WE);
    if (i >= 300) {
      ASSERT_EQ(e.status, EstimatorStatus::kOk) << e.message;
      p.push_back(e.pose.p_c);
      reported = e.position_std;
    }
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : p) mean += v / p.size();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& v : p) cov += (v - mean) * (v - mean).transpose() / p.size();
  const double empirical = std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov)
                                         .eigenvalues()
                                         .maxCoeff());
  std::printf("position std: reported %.3g mm, empirical %.3g mm\n", reported * 1e3,
              empirical * 1e3);
  EXPECT_NEAR(empirical, reported, 0.3 * reported);
}

}  // namespace
}  // namespace capsim::controller
