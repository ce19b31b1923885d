#pragma once
// A tether described physically, discretized into N rigid links joined by elastic joints.
//
// Derivation (Euler-Bernoulli, small deflection). A cantilever of length L, bending stiffness EI,
// carries a bending moment M(x) at the section x (x = 0 at the clamp). Its tip deflection is
//   delta = integral_0^L M(x) (L - x) / EI dx.
// The discrete chain has N equal links of length l = L / N and a joint at every link end,
// x_j = j l for j = 0..N (j = 0 the clamp, j = N the tether-capsule joint). A joint of stiffness
// k_j turns by M(x_j) / k_j, and the tip moves by that times (L - x_j), so
//   delta_N = sum_j M(x_j) (L - x_j) / k_j.
// Choosing k_j = EI / (w_j l), with w_j = 1/2 at the two end joints and 1 in between, makes delta_N
// the trapezoidal rule for the integral above: exact to O(1 / N^2) for any load. For a tip load
// (M = P (L - x)) the ratio delta_N / delta is 1 + 1 / (2 N^2) (0.5 % at N = 10), for the tether's
// own weight (M = w (L - x)^2 / 2, exact in the chain because the link masses sit where the beam's
// mass is) it is 1 + 1 / N^2 (1 % at N = 10). The naive choice, every k = EI / l with the first
// joint at the clamp and none at the tip, is the left Riemann sum and over-predicts the tip-load
// deflection by (N + 1)(2N + 1) / (2 N^2), 15.5 % at N = 10. We keep equal links (the link joints sit
// at real link ends, so collision geometry and mass stay where they are) and put the correction in
// the end stiffnesses: each end joint stands for half a link of beam, so it is twice as stiff.
// Torsion (GJ) and damping use the same weights, so every joint has the same time constant c / k.
//
// Damping is a viscous bending/torsion moment per unit curvature rate: a beam segment of length s
// gives c = damping / s (N m s / rad), the convention of the scene key tether.damping.
//
// Links are solid cylinders of diameter d: about the COM in the link frame K (Kx along the axis),
// I_xx = m r^2 / 2, I_yy = I_zz = m (3 r^2 + l^2) / 12.
//
// Pure header: Eigen only, no Bullet. Never throws; ValidateTetherParams reports bad input.
#include <cmath>
#include <string>

#include <Eigen/Core>

namespace capsim::tether {

struct TetherParams {
  int links = 20;                    // rigid links N (>= 1), the capsule excluded
  double length = 0.40;              // L, m, anchor to capsule
  double diameter = 0.006;           // d, m
  double mass = 0.020;               // kg, whole tether
  double bending_stiffness = 1e-4;   // EI, N m^2
  double torsional_stiffness = 1e-4;  // GJ, N m^2
  double damping = 1e-4;             // viscous bending/torsion damping per unit length, N m^2 s
  double friction = 0.3;             // Coulomb coefficient against static geometry
};

// Empty when usable, else a one-line reason naming the field ("tether.links: expected >= 1, got 0").
inline std::string ValidateTetherParams(const TetherParams& p) {
  auto positive = [](const char* name, double v) -> std::string {
    if (!(v > 0) || !std::isfinite(v)) return std::string("tether.") + name + ": expected > 0, got " + std::to_string(v);
    return "";
  };
  auto non_negative = [](const char* name, double v) -> std::string {
    if (!(v >= 0) || !std::isfinite(v)) return std::string("tether.") + name + ": expected >= 0, got " + std::to_string(v);
    return "";
  };
  if (p.links < 1) return "tether.links: expected an integer >= 1, got " + std::to_string(p.links);
  for (const std::string& e :
       {positive("length", p.length), positive("diameter", p.diameter), positive("mass", p.mass),
        positive("bending_stiffness", p.bending_stiffness),
        positive("torsional_stiffness", p.torsional_stiffness), non_negative("damping", p.damping),
        non_negative("friction", p.friction)}) {
    if (!e.empty()) return e;
  }
  return "";
}

// Derived per-link and per-joint quantities of an N-link chain (see the derivation above).
struct TetherDiscretization {
  int links = 0;                 // N
  double link_length = 0;        // l = L / N, m
  double link_mass = 0;          // m / N, kg
  double radius = 0;             // d / 2, m
  Eigen::Vector3d link_inertia = Eigen::Vector3d::Zero();  // (I_xx, I_yy, I_zz) about the COM in K, kg m^2
  double bending_stiffness = 0;  // EI / l, interior joint, N m / rad
  double torsional_stiffness = 0;  // GJ / l, interior joint, N m / rad
  double bending_damping = 0;    // damping / l, interior joint, N m s / rad
  double torsional_damping = 0;  // damping / l, interior joint, N m s / rad

  // Trapezoid weight w_j of joint j in 0..N: the fraction of a link of beam it stands for.
  double JointWeight(int j) const { return (j == 0 || j == links) ? 0.5 : 1.0; }
  double BendingStiffness(int j) const { return bending_stiffness / JointWeight(j); }
  double TorsionalStiffness(int j) const { return torsional_stiffness / JointWeight(j); }
  double BendingDamping(int j) const { return bending_damping / JointWeight(j); }
  double TorsionalDamping(int j) const { return torsional_damping / JointWeight(j); }
};

// p must satisfy ValidateTetherParams.
inline TetherDiscretization Discretize(const TetherParams& p) {
  TetherDiscretization d;
  d.links = p.links;
  d.link_length = p.length / p.links;
  d.link_mass = p.mass / p.links;
  d.radius = 0.5 * p.diameter;
  const double r2 = d.radius * d.radius;
  const double l2 = d.link_length * d.link_length;
  d.link_inertia = Eigen::Vector3d(0.5 * d.link_mass * r2, d.link_mass * (3 * r2 + l2) / 12,
                                   d.link_mass * (3 * r2 + l2) / 12);
  d.bending_stiffness = p.bending_stiffness / d.link_length;
  d.torsional_stiffness = p.torsional_stiffness / d.link_length;
  d.bending_damping = p.damping / d.link_length;
  d.torsional_damping = p.damping / d.link_length;
  return d;
}

// Euler-Bernoulli references for a horizontal cantilever (small deflection), m.
inline double CantileverTipDeflectionUnderTipLoad(double load, double length, double EI) {
  return load * length * length * length / (3 * EI);
}
inline double CantileverTipDeflectionUnderOwnWeight(double weight_per_length, double length,
                                                    double EI) {
  return weight_per_length * length * length * length * length / (8 * EI);
}

}  // namespace capsim::tether
