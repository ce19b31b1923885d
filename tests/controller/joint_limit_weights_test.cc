// Chan-Dubey joint-limit weights, eqs. (23)-(24): the gradient against central differences, the
// unbounded growth at either limit, and the direction rule.
#include <cmath>

#include <gtest/gtest.h>

#include "controller/joint_limit_weights.h"

namespace capsim::controller {
namespace {

constexpr double kLower = -1.6, kUpper = 2.4;  // rad, an asymmetric range

// Central difference with h = 1e-6 rad at points at least 0.05 rad inside the limits: truncation
// h^2/6 |h'''| <~ 1e-12 * 1e7 = 1e-5 absolute near the ends against |h'| ~ 1e4 there, roundoff
// eps |h| / h ~ 1e-7; a relative 1e-6 (plus 1e-8 absolute at mid-range) holds with margin.
TEST(JointLimitWeights, GradientMatchesCentralDifference) {
  const double h = 1e-6;
  for (double q = kLower + 0.05; q <= kUpper - 0.05; q += 0.0371) {
    const double fd = (CalcJointLimitCostTerm(kLower, kUpper, q + h) -
                       CalcJointLimitCostTerm(kLower, kUpper, q - h)) / (2 * h);
    const double g = CalcJointLimitCostGradient(kLower, kUpper, q);
    EXPECT_NEAR(g, fd, 1e-6 * std::abs(fd) + 1e-8) << "q " << q;
  }
}

TEST(JointLimitWeights, CostIsOneAtMidRangeWithZeroGradient) {
  const double mid = 0.5 * (kLower + kUpper);
  EXPECT_DOUBLE_EQ(CalcJointLimitCostTerm(kLower, kUpper, mid), 1.0);
  EXPECT_NEAR(CalcJointLimitCostGradient(kLower, kUpper, mid), 0.0, 1e-15);
  Eigen::VectorXd lower(2), upper(2), q(2);
  lower << kLower, -1;
  upper << kUpper, 1;
  q << mid, 0;
  EXPECT_DOUBLE_EQ(CalcJointLimitCost(lower, upper, q), 2.0);
}

TEST(JointLimitWeights, WeightGrowsWithoutBoundAtEitherLimit) {
  for (double sign : {+1.0, -1.0}) {
    JointLimitWeights weights(1);
    Eigen::VectorXd lower(1), upper(1), q(1), w_inv(1);
    lower << kLower;
    upper << kUpper;
    double previous_weight = 1;
    for (int k = 1; k <= 12; ++k) {
      const double gap = std::pow(10.0, -k);  // rad from the limit
      q << (sign > 0 ? kUpper - gap : kLower + gap);
      weights.Update(lower, upper, q, w_inv);
      const double weight = 1 / w_inv(0);
      EXPECT_GT(weight, previous_weight) << "gap " << gap;
      // |dh/dq| ~ range^2 / (4 range gap^2) near a limit
      EXPECT_GT(weight, 0.9 * (kUpper - kLower) / (4 * gap * gap)) << "gap " << gap;
      previous_weight = weight;
    }
    EXPECT_GT(previous_weight, 1e20);
    q << (sign > 0 ? kUpper : kLower);
    weights.Update(lower, upper, q, w_inv);
    EXPECT_EQ(w_inv(0), 0.0);  // infinite weight at the limit: the joint is frozen
  }
}

TEST(JointLimitWeights, MovingAwayFromLimitGivesUnitWeight) {
  JointLimitWeights weights(1);
  Eigen::VectorXd lower(1), upper(1), q(1), w_inv(1);
  lower << kLower;
  upper << kUpper;
  q << kUpper - 0.1;
  weights.Update(lower, upper, q, w_inv);
  EXPECT_LT(w_inv(0), 0.1);  // first call: weighted
  q << kUpper - 0.2;         // moved away: |dh/dq| fell
  weights.Update(lower, upper, q, w_inv);
  EXPECT_EQ(w_inv(0), 1.0);
  q << kUpper - 0.15;        // toward again
  weights.Update(lower, upper, q, w_inv);
  EXPECT_DOUBLE_EQ(w_inv(0), 1 / (1 + std::abs(CalcJointLimitCostGradient(kLower, kUpper,
                                                                            kUpper - 0.15))));
  weights.Reset();
  q << kUpper - 0.3;
  weights.Update(lower, upper, q, w_inv);
  EXPECT_LT(w_inv(0), 1.0);  // after Reset every joint is weighted again
}

}  // namespace
}  // namespace capsim::controller
