// Bicubic Hermite field map of an axisymmetric cylinder field.
//
// On a cell [rho_i, rho_i + h] x [z_j, z_j + h] with local coordinates t = (rho - rho_i)/h and
// s = (z - z_j)/h, each component f in {B_rho, B_z} is the tensor-product cubic
//   f(t, s) = sum_{a, b in {0, 1}} [ V_a(t) V_b(s) f_ab + h D_a(t) V_b(s) f_rho,ab
//                                   + h V_a(t) D_b(s) f_z,ab + h^2 D_a(t) D_b(s) f_rhoz,ab ]
// with the cubic Hermite basis V_0 = (1 + 2t)(1 - t)^2, V_1 = t^2 (3 - 2t), D_0 = t (1 - t)^2,
// D_1 = t^2 (t - 1). It reproduces f, f_rho, f_z and f_rhoz at the four corners, so it is C1
// across cell edges, and for smooth f its error is O(h^4 max|d4 f|) (de Boor, "A Practical Guide to
// Splines", ch. XVII). The exact node derivatives come from the closed-form gradient and Hessian.
#include "magnetics/field_map.h"

#include <cmath>
#include <cstdio>
#include <new>
#include <utility>

#include "magnetics/cylinder_field.h"

namespace capsim::magnetics {
namespace {

// A cell within this fraction of max(R, L) of the side-wall sheet counts as touching it, so that a
// node rounding onto the edge ring (where the exact model is undefined) never feeds a valid cell.
constexpr double kSheetTouchTolerance = 1e-9;

struct HermiteBasis {
  double v0, v1, d0, d1;  // V_0, V_1, h D_0, h D_1 (derivative weights carry h)
};

// For messages: %g keeps them short ("1e-05", "1000001").
std::string ShortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

inline HermiteBasis Basis(double t, double h) {
  const double t2 = t * t;
  const double t3 = t2 * t;
  return {2 * t3 - 3 * t2 + 1, -2 * t3 + 3 * t2, h * (t3 - 2 * t2 + t), h * (t3 - t2)};
}

// d/d(position) of the basis: d/dt divided by h.
inline HermiteBasis BasisDerivative(double t, double inv_h) {
  const double t2 = t * t;
  return {(6 * t2 - 6 * t) * inv_h, (-6 * t2 + 6 * t) * inv_h, 3 * t2 - 4 * t + 1, 3 * t2 - 2 * t};
}

// Adds the contribution of one corner node to (B_rho, B_z), given its basis weights along rho (a)
// and z (b).
inline void Accumulate(const double* n, double va, double da, double vb, double db, double* brho,
                       double* bz) {
  const double w_f = va * vb;
  const double w_r = da * vb;
  const double w_z = va * db;
  const double w_rz = da * db;
  *brho += w_f * n[kBrho] + w_r * n[kBrhoDrho] + w_z * n[kBrhoDz] + w_rz * n[kBrhoDrhoDz];
  *bz += w_f * n[kBz] + w_r * n[kBzDrho] + w_z * n[kBzDz] + w_rz * n[kBzDrhoDz];
}

}  // namespace

const char* FieldMapStatusName(FieldMapStatus status) {
  switch (status) {
    case FieldMapStatus::kOk:
      return "ok";
    case FieldMapStatus::kNonFinitePoint:
      return "non-finite point";
    case FieldMapStatus::kOutOfGrid:
      return "outside the map's grid";
    case FieldMapStatus::kExcludedCell:
      return "in a cell touching the magnet's side wall, where the map does not interpolate";
    case FieldMapStatus::kEmptyMap:
      return "empty map";
  }
  return "unknown";
}

bool FieldMap::IsNodeUsed(int i, int j) const {
  for (int cj = j - 1; cj <= j; ++cj) {
    for (int ci = i - 1; ci <= i; ++ci) {
      if (ci >= 0 && cj >= 0 && ci < n_rho_ - 1 && cj < n_z_ - 1 && IsCellValid(ci, cj)) {
        return true;
      }
    }
  }
  return false;
}

void FieldMap::ComputeCellValidity() {
  const double R = magnet_.radius;
  const double half_L = 0.5 * magnet_.length;
  const double tol = kSheetTouchTolerance * std::fmax(R, magnet_.length);
  cell_valid_.assign(static_cast<std::size_t>(n_rho_ - 1) * (n_z_ - 1), 1);
  for (int j = 0; j < n_z_ - 1; ++j) {
    // the sheet spans z in [0, L/2] in this quadrant: only rows starting at or below L/2 meet it
    if (z_at(j) > half_L + tol) break;
    for (int i = 0; i < n_rho_ - 1; ++i) {
      if (rho_at(i) <= R + tol && rho_at(i + 1) >= R - tol) {
        cell_valid_[static_cast<std::size_t>(j) * (n_rho_ - 1) + i] = 0;
      }
    }
  }
}

bool FieldMap::Assign(const CylinderMagnet& magnet, double step, int n_rho, int n_z,
                      std::vector<double> data, std::string* error) {
  *this = FieldMap();
  if (!IsValid(magnet)) {
    *error = "magnet: expected finite radius > 0, length > 0 and remanence != 0";
    return false;
  }
  if (!(std::isfinite(step) && step > 0)) {
    *error = "step: expected a finite value > 0";
    return false;
  }
  if (n_rho < 2 || n_z < 2 ||
      static_cast<std::int64_t>(n_rho) * static_cast<std::int64_t>(n_z) > kFieldMapMaxNodes) {
    *error = "grid: expected 2 to " + std::to_string(kFieldMapMaxNodes) +
             " nodes with at least 2 per axis, got " + std::to_string(n_rho) + " x " +
             std::to_string(n_z);
    return false;
  }
  const std::size_t expected =
      static_cast<std::size_t>(n_rho) * static_cast<std::size_t>(n_z) * kFieldMapNodeStride;
  if (data.size() != expected) {
    *error = "data: expected " + std::to_string(expected) + " values, got " +
             std::to_string(data.size());
    return false;
  }
  magnet_ = magnet;
  step_ = step;
  inv_step_ = 1.0 / step;
  n_rho_ = n_rho;
  n_z_ = n_z;
  data_ = std::move(data);
  try {
    ComputeCellValidity();
  } catch (const std::bad_alloc&) {
    *this = FieldMap();
    *error = "grid: out of memory";
    return false;
  }
  for (int j = 0; j < n_z_; ++j) {
    for (int i = 0; i < n_rho_; ++i) {
      if (!IsNodeUsed(i, j)) continue;
      const double* n = node(i, j);
      for (int k = 0; k < kFieldMapNodeStride; ++k) {
        if (!std::isfinite(n[k])) {
          *error = "data: non-finite value at node (" + std::to_string(i) + ", " +
                   std::to_string(j) + "), slot " + std::to_string(k);
          *this = FieldMap();
          return false;
        }
      }
    }
  }
  return true;
}

FieldMapStatus FieldMap::LookupRhoZ(double rho, double z, Eigen::Vector2d* B_rhoz,
                                    Eigen::Matrix2d* dB_rhoz) const {
  if (!(std::isfinite(rho) && std::isfinite(z))) return FieldMapStatus::kNonFinitePoint;
  if (n_rho_ == 0) return FieldMapStatus::kEmptyMap;
  // mirror z -> -z: B_rho odd, B_z even (header comment)
  const double z_sign = z < 0 ? -1.0 : 1.0;
  const double zq = std::fabs(z);
  if (rho < 0 || rho > rho_max() || zq > z_max()) return FieldMapStatus::kOutOfGrid;

  int i = static_cast<int>(rho * inv_step_);
  int j = static_cast<int>(zq * inv_step_);
  if (i > n_rho_ - 2) i = n_rho_ - 2;
  if (j > n_z_ - 2) j = n_z_ - 2;
  if (!IsCellValid(i, j)) {
    // a point on the low edge of an excluded cell still belongs to the valid neighbour below
    const bool on_rho_edge = i > 0 && rho <= rho_at(i) && IsCellValid(i - 1, j);
    const bool on_z_edge = j > 0 && zq <= z_at(j) && IsCellValid(i, j - 1);
    if (on_rho_edge) {
      --i;
    } else if (on_z_edge) {
      --j;
    } else {
      return FieldMapStatus::kExcludedCell;
    }
  }
  const double t = (rho - rho_at(i)) * inv_step_;
  const double s = (zq - z_at(j)) * inv_step_;
  const HermiteBasis a = Basis(t, step_);
  const HermiteBasis b = Basis(s, step_);
  const double* n00 = node(i, j);
  const double* n10 = n00 + kFieldMapNodeStride;
  const double* n01 = node(i, j + 1);
  const double* n11 = n01 + kFieldMapNodeStride;

  double brho = 0;
  double bz = 0;
  Accumulate(n00, a.v0, a.d0, b.v0, b.d0, &brho, &bz);
  Accumulate(n10, a.v1, a.d1, b.v0, b.d0, &brho, &bz);
  Accumulate(n01, a.v0, a.d0, b.v1, b.d1, &brho, &bz);
  Accumulate(n11, a.v1, a.d1, b.v1, b.d1, &brho, &bz);
  *B_rhoz = Eigen::Vector2d(z_sign * brho, bz);

  if (dB_rhoz != nullptr) {
    const HermiteBasis da = BasisDerivative(t, inv_step_);
    const HermiteBasis db = BasisDerivative(s, inv_step_);
    double brho_r = 0, bz_r = 0, brho_z = 0, bz_z = 0;
    Accumulate(n00, da.v0, da.d0, b.v0, b.d0, &brho_r, &bz_r);
    Accumulate(n10, da.v1, da.d1, b.v0, b.d0, &brho_r, &bz_r);
    Accumulate(n01, da.v0, da.d0, b.v1, b.d1, &brho_r, &bz_r);
    Accumulate(n11, da.v1, da.d1, b.v1, b.d1, &brho_r, &bz_r);
    Accumulate(n00, a.v0, a.d0, db.v0, db.d0, &brho_z, &bz_z);
    Accumulate(n10, a.v1, a.d1, db.v0, db.d0, &brho_z, &bz_z);
    Accumulate(n01, a.v0, a.d0, db.v1, db.d1, &brho_z, &bz_z);
    Accumulate(n11, a.v1, a.d1, db.v1, db.d1, &brho_z, &bz_z);
    // B_rho(rho, z) = -B_rho(rho, -z): d/drho flips sign, d/dz does not; B_z the other way round
    (*dB_rhoz)(0, 0) = z_sign * brho_r;
    (*dB_rhoz)(0, 1) = brho_z;
    (*dB_rhoz)(1, 0) = bz_r;
    (*dB_rhoz)(1, 1) = z_sign * bz_z;
  }
  return FieldMapStatus::kOk;
}

FieldMapStatus FieldMap::Lookup(const Eigen::Vector3d& p_EoQ_E, Eigen::Vector3d* B_Q_E) const {
  const double x = p_EoQ_E.x();
  const double y = p_EoQ_E.y();
  if (!(std::isfinite(x) && std::isfinite(y))) return FieldMapStatus::kNonFinitePoint;
  const double rho = std::sqrt(x * x + y * y);
  Eigen::Vector2d b;
  const FieldMapStatus status = LookupRhoZ(rho, p_EoQ_E.z(), &b);
  if (status != FieldMapStatus::kOk) return status;
  // B = B_rho e_rho + B_z e_z; on the axis B_rho vanishes (it is odd in rho)
  if (rho > 0) {
    const double k = b[0] / rho;
    *B_Q_E = Eigen::Vector3d(k * x, k * y, b[1]);
  } else {
    *B_Q_E = Eigen::Vector3d(0, 0, b[1]);
  }
  return FieldMapStatus::kOk;
}

std::string ValidateFieldMapSpec(const CylinderMagnet& magnet, const FieldMapGridSpec& grid) {
  auto bad = [](const char* field, const char* expected, double got) {
    return std::string(field) + ": expected " + expected + ", got " + ShortNumber(got);
  };
  if (!(std::isfinite(magnet.radius) && magnet.radius > 0)) {
    return bad("radius", "a finite value > 0 (m)", magnet.radius);
  }
  if (!(std::isfinite(magnet.length) && magnet.length > 0)) {
    return bad("length", "a finite value > 0 (m)", magnet.length);
  }
  if (!(std::isfinite(magnet.remanence) && magnet.remanence != 0)) {
    return bad("remanence", "a finite non-zero value (T)", magnet.remanence);
  }
  if (!(std::isfinite(grid.rho_max) && grid.rho_max > 0)) {
    return bad("rho_max", "a finite value > 0 (m)", grid.rho_max);
  }
  if (!(std::isfinite(grid.z_max) && grid.z_max > 0)) {
    return bad("z_max", "a finite value > 0 (m)", grid.z_max);
  }
  if (!(std::isfinite(grid.step) && grid.step > 0)) {
    return bad("step", "a finite value > 0 (m)", grid.step);
  }
  const double n_rho = std::ceil(grid.rho_max / grid.step) + 1;
  const double n_z = std::ceil(grid.z_max / grid.step) + 1;
  if (n_rho * n_z > static_cast<double>(kFieldMapMaxNodes)) {
    return "step: " + ShortNumber(grid.step) + " m gives " + ShortNumber(n_rho) + " x " +
           ShortNumber(n_z) + " nodes, more than the limit of " +
           std::to_string(kFieldMapMaxNodes) + "; expected a larger step";
  }
  return std::string();
}

bool BuildFieldMap(const CylinderMagnet& magnet, const FieldMapGridSpec& grid, FieldMap* map,
                   std::string* error) {
  *map = FieldMap();
  *error = ValidateFieldMapSpec(magnet, grid);
  if (!error->empty()) return false;
  // round the extent up to whole steps; the tiny slack keeps an exact multiple from gaining a node
  const int n_rho = static_cast<int>(std::ceil(grid.rho_max / grid.step * (1 - 1e-12))) + 1;
  const int n_z = static_cast<int>(std::ceil(grid.z_max / grid.step * (1 - 1e-12))) + 1;
  std::vector<double> data;
  try {
    data.resize(static_cast<std::size_t>(n_rho) * n_z * kFieldMapNodeStride);
  } catch (const std::bad_alloc&) {
    *error =
        "grid: out of memory for " + std::to_string(n_rho) + " x " + std::to_string(n_z) + " nodes";
    return false;
  }
  const double nan = std::nan("");
  for (int j = 0; j < n_z; ++j) {
    for (int i = 0; i < n_rho; ++i) {
      double* n = &data[(static_cast<std::size_t>(j) * n_rho + i) * kFieldMapNodeStride];
      // same node coordinates as FieldMap::rho_at / z_at
      const Eigen::Vector3d p_EoQ_E(i * grid.step, 0, j * grid.step);
      if (!IsFieldDefined(magnet, p_EoQ_E)) {
        for (int k = 0; k < kFieldMapNodeStride; ++k) n[k] = nan;
        continue;
      }
      Eigen::Vector3d B;
      Eigen::Matrix3d gradB;
      std::array<Eigen::Matrix3d, 3> hessB;
      CalcCylinderFieldHessian(magnet, p_EoQ_E, &B, &gradB, &hessB);
      // at y = 0, x = rho: e_rho = e_x, so B_rho = B_x and d/drho = d/dx
      n[kBrho] = B.x();
      n[kBrhoDrho] = gradB(0, 0);
      n[kBrhoDz] = gradB(0, 2);
      n[kBrhoDrhoDz] = hessB[0](0, 2);
      n[kBz] = B.z();
      n[kBzDrho] = gradB(2, 0);
      n[kBzDz] = gradB(2, 2);
      n[kBzDrhoDz] = hessB[2](0, 2);
    }
  }
  return map->Assign(magnet, grid.step, n_rho, n_z, std::move(data), error);
}

}  // namespace capsim::magnetics
