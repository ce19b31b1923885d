// Gauss-Legendre rule of the exact wrench model.
#include "magnetics/wrench_gauss_legendre.h"

#include <gtest/gtest.h>

#include <cmath>

namespace capsim::magnetics {
namespace {

// int_{-1}^{1} x^k dx = 2 / (k + 1) for even k, 0 for odd k.
double Moment(int k) { return k % 2 == 1 ? 0.0 : 2.0 / (k + 1); }

double Apply(const GaussLegendreRule& rule, int k) {
  double s = 0;
  for (int i = 0; i < rule.n; ++i) s += rule.w[i] * std::pow(rule.x[i], k);
  return s;
}

// Exact through degree 2n - 1 (rounding: n terms of size <= 2, so 1e-14 absolute), and not exact at
// degree 2n (the error there is 2^(2n+1) (n!)^4 / ((2n+1) ((2n)!)^3) * (2n)! > 1e-14 for n <= 20),
// which shows the test can fail.
TEST(GaussLegendre, ExactThroughDegreeTwoNMinusOne) {
  for (int n = 1; n <= kMaxGaussLegendreNodes; ++n) {
    const GaussLegendreRule rule = MakeGaussLegendreRule(n);
    ASSERT_EQ(rule.n, n);
    for (int k = 0; k <= 2 * n - 1; ++k) {
      EXPECT_NEAR(Apply(rule, k), Moment(k), 1e-14) << "n = " << n << ", k = " << k;
    }
    if (n <= 20) {
      EXPECT_GT(std::abs(Apply(rule, 2 * n) - Moment(2 * n)), 1e-14) << "n = " << n;
    }
    for (int i = 1; i < n; ++i) EXPECT_LT(rule.x[i - 1], rule.x[i]);
  }
}

TEST(GaussLegendre, KnownThreePointRule) {
  const GaussLegendreRule rule = MakeGaussLegendreRule(3);
  EXPECT_NEAR(rule.x[0], -std::sqrt(0.6), 4e-16);  // a few ulp
  EXPECT_EQ(rule.x[1], 0.0);
  EXPECT_NEAR(rule.x[2], std::sqrt(0.6), 4e-16);  // a few ulp
  EXPECT_NEAR(rule.w[0], 5.0 / 9, 4e-16);         // a few ulp
  EXPECT_NEAR(rule.w[1], 8.0 / 9, 4e-16);         // a few ulp
}

TEST(GaussLegendre, ClampsNodeCountIntoRange) {
  EXPECT_EQ(MakeGaussLegendreRule(0).n, 1);
  EXPECT_EQ(MakeGaussLegendreRule(1000).n, kMaxGaussLegendreNodes);
}

}  // namespace
}  // namespace capsim::magnetics
