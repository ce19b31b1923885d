#pragma once
// Shared helpers of the wrench and Jacobian tests: seeded random configurations, central
// differences of the wrench, an independent point-dipole field, and block comparisons.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "magnetics/wrench.h"

namespace capsim::magnetics::wrench_test {

using Vector6d = Eigen::Matrix<double, 6, 1>;

struct Config {
  Eigen::Vector3d p;   // m
  Eigen::Vector3d ma;  // unit
  Eigen::Vector3d mc;  // unit
};

inline Vector6d Stack(const Wrench& w) {
  Vector6d v;
  v << w.force, w.torque;
  return v;
}

inline Eigen::Vector3d RandomUnit(std::mt19937_64* rng) {
  std::normal_distribution<double> g(0, 1);
  Eigen::Vector3d v(g(*rng), g(*rng), g(*rng));
  return v.normalized();
}

// n configurations, deterministic for a seed, each passing ValidateWrenchInput, with |p| uniform in
// [r_min, r_max] about a random direction.
inline std::vector<Config> RandomConfigs(const MagnetPair& magnets, int n, double r_min,
                                         double r_max, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> radius(r_min, r_max);
  std::vector<Config> out;
  while (static_cast<int>(out.size()) < n) {
    Config c{radius(rng) * RandomUnit(&rng), RandomUnit(&rng), RandomUnit(&rng)};
    if (*ValidateWrenchInput(magnets, c.p, c.ma, c.mc) == '\0') out.push_back(c);
  }
  return out;
}

// Independent point-dipole field: B = mu0 / (4 pi r^3) (3 (m.p^) p^ - m), T.
inline Eigen::Vector3d PointDipoleField(const Eigen::Vector3d& m, const Eigen::Vector3d& p) {
  const double r = p.norm();
  const Eigen::Vector3d ph = p / r;
  return 1e-7 / (r * r * r) * (3 * m.dot(ph) * ph - m);
}

// Central-difference J_F (6 x 9) of CalcWrench(model) with steps h_p (m) and h_m (dimensionless).
inline WrenchJacobian CentralDifferenceJacobian(WrenchModel model, const MagnetPair& magnets,
                                                const Config& c, double h_p, double h_m) {
  WrenchJacobian J;
  for (int k = 0; k < 9; ++k) {
    Config plus = c, minus = c;
    Eigen::Vector3d* vp = k < 3 ? &plus.p : k < 6 ? &plus.ma : &plus.mc;
    Eigen::Vector3d* vm = k < 3 ? &minus.p : k < 6 ? &minus.ma : &minus.mc;
    const double h = k < 3 ? h_p : h_m;
    (*vp)(k % 3) += h;
    (*vm)(k % 3) -= h;
    J.col(k) = (Stack(CalcWrench(model, magnets, plus.p, plus.ma, plus.mc)) -
                Stack(CalcWrench(model, magnets, minus.p, minus.ma, minus.mc))) /
               (2 * h);
  }
  return J;
}

// Max-abs relative difference of a 3 x 3 block of two Jacobians, relative to the larger max-abs
// entry of the two blocks (a block can be small only where all its entries are).
inline double BlockRelativeError(const WrenchJacobian& a, const WrenchJacobian& b, int row,
                                 int col) {
  const Eigen::Matrix3d x = a.block<3, 3>(row, col), y = b.block<3, 3>(row, col);
  const double scale = std::max(x.cwiseAbs().maxCoeff(), y.cwiseAbs().maxCoeff());
  return scale == 0 ? 0 : (x - y).cwiseAbs().maxCoeff() / scale;
}

inline const char* BlockName(int row, int col) {
  static const char* names[2][3] = {{"F_p", "F_ma", "F_mc"}, {"T_p", "T_ma", "T_mc"}};
  return names[row / 3][col / 3];
}

// |a - b| / max(|a|, |b|); 0 when both are zero (e.g. the torque in an aligned pose).
inline double RelativeError(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double scale = std::max(a.norm(), b.norm());
  return scale == 0 ? 0 : (a - b).norm() / scale;
}

// Worst BlockRelativeError of each of the six blocks (row-major F_p .. T_mc) between the analytic
// J_F of CalcWrenchAndJacobian and central differences, over the configurations.
inline std::array<double, 6> WorstBlockErrors(WrenchModel model, const MagnetPair& magnets,
                                              const std::vector<Config>& configs, double h_p,
                                              double h_m) {
  std::array<double, 6> worst{};
  for (const Config& c : configs) {
    Wrench w;
    WrenchJacobian J;
    if (!CalcWrenchAndJacobian(model, magnets, c.p, c.ma, c.mc, &w, &J)) {
      worst.fill(INFINITY);
      return worst;
    }
    const WrenchJacobian J_cd = CentralDifferenceJacobian(model, magnets, c, h_p, h_m);
    for (int b = 0; b < 6; ++b) {
      worst[b] = std::max(worst[b], BlockRelativeError(J, J_cd, 3 * (b / 3), 3 * (b % 3)));
    }
  }
  return worst;
}

// Time derivative along p(t) = p + v t, ma(t) = exp(S(wa) t) ma, mc(t) = exp(S(wc) t) mc, by
// central differences with step dt (s).
inline Vector6d WrenchRateByCentralDifference(WrenchModel model, const MagnetPair& magnets,
                                              const Config& c, const Eigen::Vector3d& v,
                                              const Eigen::Vector3d& wa, const Eigen::Vector3d& wc,
                                              double dt) {
  auto at = [&](double t) {
    const Eigen::Vector3d ma =
        wa.norm() == 0 ? c.ma : Eigen::AngleAxisd(wa.norm() * t, wa.normalized()) * c.ma;
    const Eigen::Vector3d mc =
        wc.norm() == 0 ? c.mc : Eigen::AngleAxisd(wc.norm() * t, wc.normalized()) * c.mc;
    return Stack(CalcWrench(model, magnets, c.p + v * t, ma, mc));
  };
  return (at(dt) - at(-dt)) / (2 * dt);
}

inline Eigen::Matrix3d RandomRotation(std::mt19937_64* rng) {
  std::normal_distribution<double> g(0, 1);
  Eigen::Quaterniond q(g(*rng), g(*rng), g(*rng), g(*rng));
  return q.normalized().toRotationMatrix();
}

}  // namespace capsim::magnetics::wrench_test
