// Gauss-Legendre rule: derivation and accuracy in wrench_gauss_legendre.h.
#include "magnetics/wrench_gauss_legendre.h"

#include <algorithm>
#include <cmath>

#include "magnetics/cylinder_magnet.h"

namespace capsim::magnetics {

GaussLegendreRule MakeGaussLegendreRule(int n) {
  GaussLegendreRule rule;
  n = std::clamp(n, 1, kMaxGaussLegendreNodes);
  rule.n = n;
  // P_n(x) and P_n'(x) by the recurrence; (x^2 - 1) P_n' = n (x P_n - P_{n-1})
  auto legendre = [n](double x, double* pn, double* dpn) {
    double p0 = 1, p1 = x;
    for (int k = 2; k <= n; ++k) {
      const double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
      p0 = p1;
      p1 = p2;
    }
    *pn = p1;
    *dpn = n * (x * p1 - p0) / (x * x - 1);
  };
  for (int i = 0; i < (n + 1) / 2; ++i) {
    double x = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double pn, dpn;
    // Newton converges quadratically from this guess; 100 is a safety bound, ~5 iterations are used
    for (int it = 0; it < 100; ++it) {
      legendre(x, &pn, &dpn);
      const double dx = pn / dpn;
      x -= dx;
      if (std::abs(dx) <= 1e-16) break;
    }
    legendre(x, &pn, &dpn);  // the weight needs P_n' at the converged node
    const double w = 2 / ((1 - x * x) * dpn * dpn);
    rule.x[n - 1 - i] = x;
    rule.w[n - 1 - i] = w;
    rule.x[i] = -x;
    rule.w[i] = w;
  }
  if (n % 2 == 1) rule.x[n / 2] = 0;  // the middle node is exactly 0
  return rule;
}

}  // namespace capsim::magnetics
