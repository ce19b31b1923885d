// Explicit complementary filter: the rotation-vector exponential, convergence from random initial
// orientations with gravity and the paper's mid-plane heading term, gyro-bias removal, and the
// mid-plane reference's geometry (exact in the mid-plane, weight falling off it).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "controller/complementary_filter.h"
#include "tests/controller/estimator_test_util.h"

namespace capsim::controller {
namespace {

using test::AngleBetween;
using test::CapsuleOrientation;
using test::EpmPose;

double RotationAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a.inverse() * b).angle();
}

// Exact formula against Eigen's AngleAxis, including the series branch near 0 (error < 1e-16).
TEST(ComplementaryFilter, RotationVectorExponentialMatchesAngleAxis) {
  for (const Eigen::Vector3d& th :
       {Eigen::Vector3d(0.3, -1.2, 2.0), Eigen::Vector3d(1e-6, 2e-7, -3e-6),
        Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(3.1, 0, 0)}) {
    const Eigen::Quaterniond q = QuaternionFromRotationVector(th);
    const Eigen::Quaterniond ref =
        th.norm() > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(th.norm(), th.normalized()))
                      : Eigen::Quaterniond::Identity();
    EXPECT_LT(RotationAngle(q, ref), 1e-12) << th.transpose();
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
  }
}

// A capsule at rest in the EPM's mid-plane under it (the line/sine start pose): gravity fixes the
// tilt and the mid-plane term the heading, with no knowledge of the start. After 20 s (40 time
// constants of k_p = 2/s, plus the slow exit from near-antipodal starts) the estimate must be
// within 1e-3 rad: the equilibrium is exact here (noise-free, reference exact in the mid-plane).
TEST(ComplementaryFilter, ConvergesFromRandomInitialOrientations) {
  const Eigen::Isometry3d X_WE = EpmPose(Eigen::Vector3d(0.4, 0, 0.12), 0.3);
  const Eigen::Matrix3d R_WC = CapsuleOrientation(0.3 + 0.2, 0.7);  // heading 0.2 rad off the field
  const Eigen::Quaterniond truth(R_WC);
  // field at the capsule in the mid-plane: along -Ez of the EPM, i.e. +(cos 0.3, sin 0.3, 0)
  const Eigen::Vector3d B_W = -0.08 * X_WE.linear().col(2);
  const Eigen::Vector3d f_W(0, 0, 9.81);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0, 1);
  for (int trial = 0; trial < 50; ++trial) {
    ComplementaryFilter filter;
    filter.Reset(Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)));
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector3d B_C = R_WC.transpose() * B_W;
      const HeadingReference h = MidPlaneHeadingReference(B_C, filter.quat_WC(), X_WE.linear(),
                                                          -Eigen::Vector3d::UnitZ(), 1.0, 0.2);
      ASSERT_TRUE(filter.Update(0.01, Eigen::Vector3d::Zero(), R_WC.transpose() * f_W, &h));
    }
    EXPECT_LT(RotationAngle(filter.quat_WC(), truth), 1e-3) << "trial " << trial;
  }
}

// A constant gyro bias is learned by the integral term (bias() -> the true bias) and leaves no
// orientation error; the capsule turns at a constant rate meanwhile. Bounds: the integral's slow
// pole is ~k_i / k_p = 0.025/s, so after 300 s the bias error is < 1e-3 of it... we allow 2 %.
TEST(ComplementaryFilter, LearnsAConstantGyroBias) {
  const Eigen::Vector3d bias_C(0.01, -0.02, 0.015);  // rad/s
  ComplementaryFilterParams params;
  params.k_i = 0.2;  // faster than the default so that the test is short
  ComplementaryFilter filter(params);
  Eigen::Quaterniond truth(CapsuleOrientation(0.1, 0.2));
  filter.Reset(truth);
  const Eigen::Vector3d omega_W(0, 0, 0.05);  // yawing at 0.05 rad/s
  const Eigen::Vector3d ref_W = Eigen::Vector3d::UnitX();
  const double dt = 0.01;
  for (int i = 0; i < 30000; ++i) {
    const Eigen::Vector3d omega_C = truth.inverse() * omega_W;
    truth = (QuaternionFromRotationVector(omega_W * dt) * truth).normalized();
    HeadingReference h;
    h.measured_C = truth.inverse() * ref_W;
    h.reference_W = ref_W;
    h.weight = 1;
    ASSERT_TRUE(filter.Update(dt, omega_C + bias_C, truth.inverse() * Eigen::Vector3d(0, 0, 9.81),
                              &h));
  }
  EXPECT_LT((filter.bias() - bias_C).norm(), 0.02 * bias_C.norm()) << filter.bias().transpose();
  EXPECT_LT(RotationAngle(filter.quat_WC(), truth), 1e-3);
}

// Without the gravity term's input (no accel) and no heading reference, the filter integrates the
// gyro exactly: a constant rate over 1 s gives exp(omega * 1 s).
TEST(ComplementaryFilter, IntegratesTheGyroExactlyWithoutCorrections) {
  ComplementaryFilter filter;
  filter.Reset(Eigen::Quaterniond::Identity());
  const Eigen::Vector3d omega(0.3, -0.2, 0.5);
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(filter.Update(0.01, omega, Eigen::Vector3d::Zero(), nullptr));
  EXPECT_LT(RotationAngle(filter.quat_WC(), QuaternionFromRotationVector(omega)), 1e-12);
  EXPECT_FALSE(filter.gravity_used());
  EXPECT_FALSE(filter.Update(-0.01, omega, Eigen::Vector3d::Zero(), nullptr));
  EXPECT_FALSE(filter.Update(0.01, Eigen::Vector3d::Constant(NAN), Eigen::Vector3d::Zero(), nullptr));
}

// The mid-plane reference at the true orientation: in the EPM's mid-plane (field along -Ez) it
// equals the measured direction at any azimuth (weight 1); in the M_x-M_z half-plane (directly
// below, off the mid-plane) too, with the weight falling as the field's radial part grows.
TEST(ComplementaryFilter, MidPlaneReferenceIsExactWhereTheFieldHasNoAzimuthalPart) {
  const Eigen::Isometry3d X_WE = EpmPose(Eigen::Vector3d(0.4, 0, 0.12), 0.0);
  const Eigen::Quaterniond q(CapsuleOrientation(0.1, 0.3));
  double last_weight = 2;
  for (double dz : {0.0, 0.005, 0.01, 0.02}) {
    // below the EPM, dz along its axis (-Wx)
    const Eigen::Vector3d p_W(0.4 - dz, 0, 0.02);
    const Eigen::Vector3d B_W =
        X_WE.linear() * magnetics::CalcCylinderField(magnetics::kPaperEpm, X_WE.inverse() * p_W);
    const HeadingReference h = MidPlaneHeadingReference(
        q.inverse() * B_W, q, X_WE.linear(), -Eigen::Vector3d::UnitZ(), 1.0, 0.2);
    EXPECT_LT(AngleBetween(h.reference_W, B_W), 1e-12) << dz;
    EXPECT_LT(h.weight, last_weight);
    last_weight = h.weight;
  }
  EXPECT_LT(last_weight, 0.6);  // 20 mm off: radial fraction ~0.5
  // in the mid-plane beside the axis (azimuth 0.3 rad): still exact, weight 1
  const Eigen::Vector3d p_W(0.4, 0.1 * std::sin(0.3), 0.12 - 0.1 * std::cos(0.3));
  const Eigen::Vector3d B_W =
      X_WE.linear() * magnetics::CalcCylinderField(magnetics::kPaperEpm, X_WE.inverse() * p_W);
  const HeadingReference h = MidPlaneHeadingReference(q.inverse() * B_W, q, X_WE.linear(),
                                                      -Eigen::Vector3d::UnitZ(), 1.0, 0.2);
  EXPECT_LT(AngleBetween(h.reference_W, B_W), 1e-9);
  EXPECT_NEAR(h.weight, 1.0, 1e-12);
}

}  // namespace
}  // namespace capsim::controller
