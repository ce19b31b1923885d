#pragma once
// Axisymmetric field map of an axially magnetized cylinder: B_rho, B_z sampled on a uniform
// (rho, z) grid over one quadrant (rho in [0, rho_max], z in [0, z_max]) together with the exact
// model's derivatives dB/drho, dB/dz and d2B/drho dz at every node, interpolated by bicubic Hermite
// (C1 across cells, O(h^4) error in smooth regions). Frame E: origin at the magnet centre, +Ez
// along its magnetization (magnetics/cylinder_field.h).
//
// Symmetry used to cover all of space from one quadrant (rotation about Ez and the mirror z -> -z,
// under which the axial magnetization is an axial vector, so B is even in z and B_rho odd):
//   B_z(rho, -z) = B_z(rho, z),   B_rho(rho, -z) = -B_rho(rho, z),   B_phi = 0.
//
// The field is real-analytic everywhere except on the side-wall current sheet (rho = R,
// |z| <= L/2), across which B_z jumps by Br and at whose rims (the edge rings) B diverges. A grid
// cell whose closed rectangle touches that sheet is therefore excluded: lookups there report
// kExcludedCell instead of a smeared value. Every other cell, inside the magnet or out, is smooth.
//
// Building and loading allocate; Lookup does not. Nothing here throws. Save/load: field_map_io.h;
// the measured interpolation error: field_map_error.h.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "magnetics/cylinder_magnet.h"

namespace capsim::magnetics {

// Grid requested from BuildFieldMap. The map covers at least [0, rho_max] x [0, z_max]: the node
// count per axis is ceil(extent / step) + 1, so the covered extent is rounded up to whole steps.
struct FieldMapGridSpec {
  double rho_max;  // m, > 0
  double z_max;    // m, > 0
  double step;     // m, > 0, the same along rho and z
};

// Per-node layout: kNodeStride doubles, in this order (units T, T/m, T/m, T/m^2).
enum FieldMapNodeSlot : int {
  kBrho = 0,
  kBrhoDrho = 1,
  kBrhoDz = 2,
  kBrhoDrhoDz = 3,
  kBz = 4,
  kBzDrho = 5,
  kBzDz = 6,
  kBzDrhoDz = 7,
};
inline constexpr int kFieldMapNodeStride = 8;

enum class FieldMapStatus {
  kOk,
  kNonFinitePoint,  // query point has a NaN or infinite coordinate
  kOutOfGrid,       // rho > rho_max or |z| > z_max of the map
  kExcludedCell,    // the cell touches the side-wall current sheet (see above)
  kEmptyMap,        // the map holds no grid (default-constructed or failed build/load)
};
const char* FieldMapStatusName(FieldMapStatus status);

class FieldMap {
 public:
  FieldMap() = default;

  // O(1) accessors.
  bool empty() const { return n_rho_ == 0; }
  const CylinderMagnet& magnet() const { return magnet_; }
  double step() const { return step_; }                    // m
  int n_rho() const { return n_rho_; }                     // nodes along rho (>= 2 when not empty)
  int n_z() const { return n_z_; }                         // nodes along z (>= 2 when not empty)
  double rho_max() const { return (n_rho_ - 1) * step_; }  // m, covered extent
  double z_max() const { return (n_z_ - 1) * step_; }      // m, covered extent
  double rho_at(int i) const { return i * step_; }         // m, node i along rho
  double z_at(int j) const { return j * step_; }           // m, node j along z
  // Node (i, j): kFieldMapNodeStride doubles, see FieldMapNodeSlot. Rho varies fastest.
  const double* node(int i, int j) const {
    return &data_[(static_cast<std::size_t>(j) * n_rho_ + i) * kFieldMapNodeStride];
  }
  const std::vector<double>& data() const { return data_; }
  // Cell (i, j) spans [rho_i, rho_i+1] x [z_j, z_j+1]; 0 <= i < n_rho-1, 0 <= j < n_z-1.
  bool IsCellValid(int i, int j) const {
    return cell_valid_[static_cast<std::size_t>(j) * (n_rho_ - 1) + i] != 0;
  }
  // True when node (i, j) is a corner of at least one valid cell, so its data must be finite.
  bool IsNodeUsed(int i, int j) const;

  // B at Q (T), in E, from the map and the symmetry above. Never allocates. On any status other
  // than kOk, *B_Q_E is left unchanged.
  //   p_EoQ_E  position of Q from the magnet centre, in E (m)
  FieldMapStatus Lookup(const Eigen::Vector3d& p_EoQ_E, Eigen::Vector3d* B_Q_E) const;

  // The interpolant in the quadrant's own coordinates (rho >= 0, z >= 0; mirrored for z < 0):
  // B_rhoz = (B_rho, B_z) in T and, when dB_rhoz is not null, its derivatives
  // dB_rhoz(a, b) = dB_a / d(rho, z)_b in T/m. Never allocates.
  FieldMapStatus LookupRhoZ(double rho, double z, Eigen::Vector2d* B_rhoz,
                            Eigen::Matrix2d* dB_rhoz = nullptr) const;

  // Assembles a map from raw parts (used by the loader and by BuildFieldMap). Returns false and
  // sets *error, leaving the map empty, when the parts are inconsistent: invalid magnet, step not
  // finite and > 0, fewer than 2 nodes per axis, data of the wrong size, or a non-finite value in a
  // node that a valid cell uses.
  bool Assign(const CylinderMagnet& magnet, double step, int n_rho, int n_z,
              std::vector<double> data, std::string* error);

 private:
  void ComputeCellValidity();

  CylinderMagnet magnet_{0, 0, 0};
  double step_ = 0;      // m
  double inv_step_ = 0;  // 1/m
  int n_rho_ = 0;
  int n_z_ = 0;
  std::vector<double> data_;              // n_rho * n_z * kFieldMapNodeStride
  std::vector<std::uint8_t> cell_valid_;  // (n_rho - 1) * (n_z - 1)
};

// Upper bound on nodes per map, so a mistyped step cannot exhaust memory (256 MB of data; a 0.25 mm
// step over 0.5 m x 0.5 m fits).
inline constexpr std::int64_t kFieldMapMaxNodes = 4'020'000;

// Empty string when `magnet` and `grid` can make a map, else a one-line reason naming the field
// ("step: expected a finite value > 0, got -1").
std::string ValidateFieldMapSpec(const CylinderMagnet& magnet, const FieldMapGridSpec& grid);

// Samples the exact model (magnetics/cylinder_field.h) at every node: B_rho, B_z from the field,
// dB/drho, dB/dz from its gradient and d2B/drho dz from its Hessian, all evaluated at (rho, 0, z)
// where rho = x. Nodes on the side-wall sheet itself (only corners of excluded cells) are stored as
// the exact model gives them, NaN on the edge ring. Returns false with *error set on an invalid
// spec.
bool BuildFieldMap(const CylinderMagnet& magnet, const FieldMapGridSpec& grid, FieldMap* map,
                   std::string* error);

}  // namespace capsim::magnetics
