#pragma once
// Magnet descriptions shared by every magnetic model. SI units.
#include <cmath>

namespace capsim::magnetics {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kMu0 = 4e-7 * kPi;  // vacuum permeability, T m / A (the paper's value)

// Axially magnetized solid cylinder; origin at its centre, +z along magnetization.
struct CylinderMagnet {
  double radius;     // R, m
  double length;     // L, m, along Ez
  double remanence;  // Br, T; magnetization M = Br / mu0 along +Ez
};

// The paper's magnets (docs/magnetics.md).
inline constexpr CylinderMagnet kPaperEpm{0.0508, 0.1016, 1.48};           // N52, 4 in x 4 in
inline constexpr CylinderMagnet kPaperCapsule{0.00555625, 0.0111125, 1.48};  // K&J D77-N52

inline double Volume(const CylinderMagnet& magnet) {
  return kPi * magnet.radius * magnet.radius * magnet.length;  // m^3
}
// |m| = Br V / mu0, A m^2.
inline double DipoleMomentMagnitude(const CylinderMagnet& magnet) {
  return magnet.remanence * Volume(magnet) / kMu0;
}
// Radius, length finite and > 0, remanence finite and != 0.
inline bool IsValid(const CylinderMagnet& magnet) {
  return std::isfinite(magnet.radius) && std::isfinite(magnet.length) &&
         std::isfinite(magnet.remanence) && magnet.radius > 0 && magnet.length > 0 &&
         magnet.remanence != 0;
}

}  // namespace capsim::magnetics
