#pragma once
// Gauss-Legendre nodes and weights on [-1, 1], computed without allocation: Newton iteration on
// P_n from the Chebyshev-like initial guess cos(pi (i + 3/4) / (n + 1/2)), P_n and P_n' by the
// three-term recurrence; w_i = 2 / ((1 - x_i^2) P_n'(x_i)^2). Exact for polynomials of degree 2n
// - 1.
#include <array>

namespace capsim::magnetics {

inline constexpr int kMaxGaussLegendreNodes = 32;

struct GaussLegendreRule {
  int n = 0;                                       // number of nodes
  std::array<double, kMaxGaussLegendreNodes> x{};  // nodes, ascending, in (-1, 1)
  std::array<double, kMaxGaussLegendreNodes> w{};  // weights, summing to 2
};

// 1 <= n <= kMaxGaussLegendreNodes; n is clamped into that range otherwise.
GaussLegendreRule MakeGaussLegendreRule(int n);

}  // namespace capsim::magnetics
