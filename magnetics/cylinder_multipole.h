#pragma once
// Private: the multipole coefficients of the cylinder's exterior expansion (cylinder_multipole.cc).
#include "magnetics/cylinder_magnet.h"

namespace capsim::magnetics::cylinder_internal {

// Terms kept in the far-field branch: n = 1 (dipole), 3 (octupole), ... 2 kMultipoleTerms - 1
// (see kFarFieldRatio in cylinder_axisymmetric.h for why six).
inline constexpr int kMultipoleTerms = 6;

// a_n of h(z) = sum_n a_n / z^(n+2) on the axis, T m^(n+2); n odd >= 1.
double MultipoleCoefficient(const CylinderMagnet& magnet, int n);

}  // namespace capsim::magnetics::cylinder_internal
