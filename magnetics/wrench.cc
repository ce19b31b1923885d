// One interface over the three wrench models (magnetics/wrench.h), input validation and model
// names.
//
// Validation decisions:
// - p, ma_hat, mc_hat must be finite and nonzero; ma_hat and mc_hat must be unit to 1e-6 (the
//   models are defined on directions; the CLI normalizes before calling).
// - Overlap: the capsule magnet is rejected unless its bounding sphere (radius sqrt(R_c^2 +
// L_c^2/4))
//   clears the EPM cylinder, i.e. the signed distance from p to the EPM exceeds that radius. This
//   guarantees no overlap for every capsule orientation (and keeps every quadrature node of kExact
//   outside the EPM and off its edge rings). It rejects no physical pose: the capsule shell (20 mm
//   diameter) keeps the magnet centre >= 10 mm from anything outside it, more than the 7.9 mm
//   sphere.
// - Exact-model grid sizes must be in [1, kMaxExactAxialNodes] x [3, kMaxExactAzimuthalNodes].
#include "magnetics/wrench.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "magnetics/dipole_wrench.h"
#include "magnetics/exact_point_wrench.h"
#include "magnetics/exact_wrench.h"

namespace capsim::magnetics {
namespace {

constexpr double kUnitTolerance = 1e-6;

bool AllFinite(const Eigen::Vector3d& v) { return v.allFinite(); }

const char* ValidateMagnet(const CylinderMagnet& m, const char* radius, const char* length,
                           const char* remanence) {
  if (!(std::isfinite(m.radius) && m.radius > 0)) return radius;
  if (!(std::isfinite(m.length) && m.length > 0)) return length;
  if (!(std::isfinite(m.remanence) && m.remanence != 0)) return remanence;
  return "";
}

// Signed distance (m) from p to the solid cylinder of radius R and length L about the unit axis u.
double SignedDistanceToCylinder(const CylinderMagnet& m, const Eigen::Vector3d& p,
                                const Eigen::Vector3d& u) {
  const double z = u.dot(p);
  const double rho = (p - z * u).norm();
  const double dr = rho - m.radius;
  const double dz = std::abs(z) - 0.5 * m.length;
  if (dr <= 0 && dz <= 0) return std::max(dr, dz);
  return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0));
}

}  // namespace

Wrench CalcWrench(WrenchModel model, const MagnetPair& magnets, const Eigen::Vector3d& p,
                  const Eigen::Vector3d& ma_hat, const Eigen::Vector3d& mc_hat) {
  switch (model) {
    case WrenchModel::kDipole:
      return CalcDipoleWrench(magnets, p, ma_hat, mc_hat);
    case WrenchModel::kExactPoint:
      return CalcExactPointWrench(magnets, p, ma_hat, mc_hat);
    case WrenchModel::kExact:
      return CalcExactWrench(magnets, p, ma_hat, mc_hat);
  }
  const double nan = std::nan("");
  return Wrench{Eigen::Vector3d::Constant(nan), Eigen::Vector3d::Constant(nan)};
}

bool CalcWrenchAndJacobian(WrenchModel model, const MagnetPair& magnets, const Eigen::Vector3d& p,
                           const Eigen::Vector3d& ma_hat, const Eigen::Vector3d& mc_hat,
                           Wrench* wrench, WrenchJacobian* J_F) {
  switch (model) {
    case WrenchModel::kDipole:
      CalcDipoleWrenchAndJacobian(magnets, p, ma_hat, mc_hat, wrench, J_F);
      return true;
    case WrenchModel::kExactPoint:
      return CalcExactPointWrenchAndJacobian(magnets, p, ma_hat, mc_hat, wrench, J_F);
    case WrenchModel::kExact:
      return false;
  }
  return false;
}

const char* ValidateWrenchInput(const MagnetPair& magnets, const Eigen::Vector3d& p,
                                const Eigen::Vector3d& ma_hat, const Eigen::Vector3d& mc_hat) {
  const char* e = ValidateMagnet(magnets.epm, "epm.radius: expected a finite value > 0",
                                 "epm.length: expected a finite value > 0",
                                 "epm.remanence: expected a finite nonzero value");
  if (*e != '\0') return e;
  e = ValidateMagnet(magnets.capsule, "capsule.radius: expected a finite value > 0",
                     "capsule.length: expected a finite value > 0",
                     "capsule.remanence: expected a finite nonzero value");
  if (*e != '\0') return e;
  if (magnets.exact_axial_nodes < 1 || magnets.exact_axial_nodes > kMaxExactAxialNodes) {
    return "exact_axial_nodes: expected an integer in [1, 32]";
  }
  if (magnets.exact_azimuthal_nodes < 3 ||
      magnets.exact_azimuthal_nodes > kMaxExactAzimuthalNodes) {
    return "exact_azimuthal_nodes: expected an integer in [3, 1024]";
  }
  if (!AllFinite(p)) return "p: expected finite components";
  if (!AllFinite(ma_hat)) return "ma: expected finite components";
  if (!AllFinite(mc_hat)) return "mc: expected finite components";
  if (ma_hat.squaredNorm() == 0) return "ma: zero vector, expected a unit direction";
  if (mc_hat.squaredNorm() == 0) return "mc: zero vector, expected a unit direction";
  if (!(std::abs(ma_hat.norm() - 1) <= kUnitTolerance)) return "ma: expected a unit vector";
  if (!(std::abs(mc_hat.norm() - 1) <= kUnitTolerance)) return "mc: expected a unit vector";
  if (p.squaredNorm() == 0) return "p: coincident magnet centres";
  const double r_bound = std::hypot(magnets.capsule.radius, 0.5 * magnets.capsule.length);
  if (!(SignedDistanceToCylinder(magnets.epm, p, ma_hat.normalized()) > r_bound)) {
    return "p: capsule magnet overlaps the EPM (its bounding sphere must clear the EPM)";
  }
  return "";
}

bool ParseWrenchModel(const char* name, WrenchModel* model) {
  if (name == nullptr || model == nullptr) return false;
  if (std::strcmp(name, "dipole") == 0) {
    *model = WrenchModel::kDipole;
  } else if (std::strcmp(name, "exact-point") == 0) {
    *model = WrenchModel::kExactPoint;
  } else if (std::strcmp(name, "exact") == 0) {
    *model = WrenchModel::kExact;
  } else {
    return false;
  }
  return true;
}

const char* WrenchModelName(WrenchModel model) {
  switch (model) {
    case WrenchModel::kDipole:
      return "dipole";
    case WrenchModel::kExactPoint:
      return "exact-point";
    case WrenchModel::kExact:
      return "exact";
  }
  return "unknown";
}

}  // namespace capsim::magnetics
