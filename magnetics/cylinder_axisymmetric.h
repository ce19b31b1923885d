#pragma once
// Private to the cylinder field: the axisymmetric field as two smooth scalar functions and their
// derivatives, and the three ways to evaluate them (closed form, near-axis series, multipole).
//
// Any axisymmetric field that is smooth on the axis can be written
//   B_x = x F(w, z),  B_y = y F(w, z),  B_z = G(w, z),   w = x^2 + y^2 = rho^2,
// with F = B_rho / rho and G = B_z smooth in w (B_rho is odd in rho, B_z even). Working with F and
// G instead of B_rho keeps every Cartesian derivative free of 1/rho (see cylinder_field.cc).
// Away from the side-wall current sheet B is curl- and divergence-free, which in these variables is
//   curl: G_w = F_z / 2,      div: G_z = -2 F - 2 w F_w,
// so G's derivatives follow from F's; only G itself is evaluated separately.
#include "magnetics/cylinder_magnet.h"

namespace capsim::magnetics::cylinder_internal {

// Branch switches (cylinder_field.cc), chosen from the errors measured against the long-double
// reference of tests/magnetics/field_reference.h for L = 2R:
// far field for r >= kFarFieldRatio * sqrt(R^2 + L^2/4): there the closed form's on-axis error has
// grown to ~1e-13 (it goes like (r/R)^3 eps: 6e-12 at 30 R, 6e-10 at 170 R) while six multipole
// terms are off by < 1e-13 ((sqrt(R^2 + L^2/4) / r)^12 truncation). With dipole + octupole alone
// the best switch would be ~200 R at ~1.5e-9, hence the extra terms.
inline constexpr double kFarFieldRatio = 12.0;
// Axis series for rho < kAxisSeriesRatio * l: series truncation ~(rho/l)^4 ~ 1e-12 and closed-form
// loss ~eps l / rho ~ 2e-13 there.
inline constexpr double kAxisSeriesRatio = 1e-3;

struct AxisymmetricJet {
  double G = 0;     // B_z, T
  double F = 0;     // B_rho / rho, T/m
  double F_w = 0;   // dF/dw, T/m^3            (order >= 1)
  double F_z = 0;   // dF/dz, T/m^2            (order >= 1)
  double F_ww = 0;  // d2F/dw2, T/m^5          (order 2)
  double F_wz = 0;  // d2F/dw dz, T/m^4        (order 2)
  double F_zz = 0;  // d2F/dz2, T/m^3          (order 2)
};

// Closed form (Derby & Olbert 2010) with forward-mode jets through cel; rho > 0 required, accurate
// for rho >= kAxisSeriesRatio * (distance of the axis point (0, z) to the nearest edge ring).
template <int kOrder>
AxisymmetricJet ClosedFormJet(const CylinderMagnet& magnet, double rho, double z);

// Closed-form B_rho and B_z only (any rho >= 0 off the edge rings).
double ClosedFormBrho(const CylinderMagnet& magnet, double rho, double z);
double ClosedFormBz(const CylinderMagnet& magnet, double rho, double z);

// Taylor series in w about the axis, from the on-axis field and its z-derivatives up to the 7th.
template <int kOrder>
AxisymmetricJet AxisSeriesJet(const CylinderMagnet& magnet, double w, double z);

// Exterior multipole expansion (dipole + kMultipoleTerms - 1 further odd terms), r > sqrt(R^2 + L^2/4).
template <int kOrder>
AxisymmetricJet MultipoleJet(const CylinderMagnet& magnet, double w, double z);

}  // namespace capsim::magnetics::cylinder_internal
