// The pose low-pass filter: its discrete step response, unbiased rate on a ramp, noise attenuation
// at the analytic ratio, heading rate perpendicular to the heading, and rejected input.
#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "controller/pose_filter.h"

namespace capsim::controller {
namespace {

constexpr double kDt = 0.01;  // s, 100 Hz

TEST(PoseFilter, FirstStepMovesByAlphaOfTheError) {
  PoseFilterParams params;
  params.position_time_constant = 0.09;
  PoseFilter filter(params);
  ASSERT_TRUE(filter.Update(0, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()));
  ASSERT_TRUE(filter.Update(kDt, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::UnitX()));
  const double alpha = kDt / (0.09 + kDt);
  EXPECT_NEAR(filter.state().p.x(), alpha, 1e-15);
  EXPECT_NEAR(filter.state().p_dot.x(), alpha / kDt, 1e-12);
}

// A ramp x = v t through a first-order filter lags by tau v; the rate estimate tends to v.
TEST(PoseFilter, RateOfRampTendsToTrueVelocity) {
  PoseFilterParams params;
  params.position_time_constant = 0.1;
  params.velocity_time_constant = 0.05;
  PoseFilter filter(params);
  const Eigen::Vector3d v(0.004, -0.002, 0);
  for (int k = 0; k <= 500; ++k) {
    ASSERT_TRUE(filter.Update(k * kDt, v * k * kDt, Eigen::Vector3d::UnitX()));
  }
  EXPECT_LT((filter.state().p_dot - v).norm(), 1e-12);
  EXPECT_LT((filter.state().p - (v * 5.0 - 0.1 * v)).norm(), 1e-12);  // lag tau v
}

// For white noise, y = a x + (1-a) y has variance a / (2 - a) of the input's.
TEST(PoseFilter, AttenuatesWhiteNoiseAtTheAnalyticRatio) {
  PoseFilterParams params;
  params.position_time_constant = 0.05;
  PoseFilter filter(params);
  std::mt19937_64 rng(42);
  std::normal_distribution<double> noise(0, 0.006);  // the paper's 6 mm
  double sum2 = 0;
  const int n = 40000;
  for (int k = 0; k < n + 100; ++k) {
    ASSERT_TRUE(filter.Update(k * kDt, Eigen::Vector3d(noise(rng), 0, 0), Eigen::Vector3d::UnitX()));
    if (k >= 100) sum2 += filter.state().p.x() * filter.state().p.x();
  }
  const double a = kDt / (0.05 + kDt);
  // 40000 correlated samples (correlation time ~ 1/a = 6 steps): standard error of the variance
  // ~ sqrt(2 * 6 / 40000) ~ 2 %; 8 % is four standard errors.
  EXPECT_NEAR(sum2 / n / (0.006 * 0.006), a / (2 - a), 0.08 * a / (2 - a));
}

TEST(PoseFilter, HeadingStaysUnitAndItsRateMatchesARotation) {
  PoseFilterParams params;
  params.heading_time_constant = 0.05;
  PoseFilter filter(params);
  const double omega = 0.3;  // rad/s about z
  for (int k = 0; k <= 400; ++k) {
    const double t = k * kDt;
    const Eigen::Vector3d h(std::cos(omega * t), std::sin(omega * t), 0);
    ASSERT_TRUE(filter.Update(t, Eigen::Vector3d::Zero(), 2.5 * h));  // any length is normalized
  }
  const FilteredPose& s = filter.state();
  EXPECT_NEAR(s.h.norm(), 1.0, 1e-15);
  EXPECT_NEAR(s.h.dot(s.h_dot), 0.0, 1e-15);
  // steady state: the filtered heading turns at omega (its lag is a constant angle)
  EXPECT_NEAR(s.h_dot.norm(), omega, 1e-3 * omega);
  EXPECT_GT(s.h.cross(s.h_dot).z(), 0);
}

TEST(PoseFilter, PassesThroughWithZeroTimeConstants) {
  PoseFilter filter(PoseFilterParams{});
  ASSERT_TRUE(filter.Update(0, Eigen::Vector3d(1, 2, 3), Eigen::Vector3d::UnitY()));
  ASSERT_TRUE(filter.Update(0.01, Eigen::Vector3d(1.01, 2, 3), Eigen::Vector3d::UnitX()));
  EXPECT_EQ(filter.state().p, Eigen::Vector3d(1.01, 2, 3));
  EXPECT_EQ(filter.state().h, Eigen::Vector3d::UnitX());
  EXPECT_NEAR(filter.state().p_dot.x(), 1.0, 1e-12);
}

TEST(PoseFilter, RejectsNonFiniteZeroHeadingAndNonIncreasingTime) {
  PoseFilter filter(PoseFilterParams{0.1, 0.1, 0});
  ASSERT_TRUE(filter.Update(1, Eigen::Vector3d(1, 0, 0), Eigen::Vector3d::UnitX()));
  const FilteredPose before = filter.state();
  EXPECT_FALSE(filter.Update(1, Eigen::Vector3d(2, 0, 0), Eigen::Vector3d::UnitX()));
  EXPECT_FALSE(filter.Update(0.5, Eigen::Vector3d(2, 0, 0), Eigen::Vector3d::UnitX()));
  EXPECT_FALSE(filter.Update(2, Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d::UnitX()));
  EXPECT_FALSE(filter.Update(2, Eigen::Vector3d(2, 0, 0), Eigen::Vector3d::Zero()));
  EXPECT_FALSE(filter.Update(INFINITY, Eigen::Vector3d(2, 0, 0), Eigen::Vector3d::UnitX()));
  EXPECT_EQ(filter.state().p, before.p);
  EXPECT_EQ(filter.state().time, before.time);
  EXPECT_STREQ(ValidatePoseFilterParams(PoseFilterParams{-1, 0, 0}),
               "filter.position_time_constant: expected a finite value >= 0 s");
}

}  // namespace
}  // namespace capsim::controller
