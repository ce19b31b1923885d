#pragma once
// The interpolation error of a field map, measured against the exact model it was sampled from.
//
// Relative error at Q: |B_map(Q) - B_exact(Q)| / |B_exact(Q)| (vector norms). Samples lie strictly
// inside every valid cell, off all nodes and cell edges, on an n x n pattern t, s = (k + 1/2) / n,
// which for odd n includes the cell centre, where the Hermite error is typically largest. Samples
// closer than `clearance` to the side-wall current sheet (rho = R, |z| <= L/2) are skipped: near
// the edge ring the field's derivatives diverge and every fixed-step interpolant loses accuracy, so
// the figure that matters for localization is the one at a stated clearance. Nothing here throws.
#include <cstdint>
#include <vector>

#include "magnetics/field_map.h"

namespace capsim::magnetics {

struct FieldMapErrorOptions {
  int samples_per_cell_axis = 5;  // n, samples per cell along each axis (n^2 per cell), >= 1
  double clearance = 0;           // m, minimum distance of a sample from the side-wall sheet
};

struct FieldMapErrorReport {
  double step = 0;                // m, the map's grid step
  double clearance = 0;           // m, as requested
  std::int64_t samples = 0;       // number of points compared
  double max_relative_error = 0;  // max over the samples
  double rms_relative_error = 0;  // root mean square over the samples
  double worst_rho = 0;           // m, where the max occurred
  double worst_z = 0;             // m
};

// Distance (m) from (rho, |z|) to the side-wall current sheet of `magnet`.
double DistanceToSideWall(const CylinderMagnet& magnet, double rho, double z);

// Compares `map` with the exact model over every valid cell. An empty map or n < 1 gives a report
// with samples = 0.
FieldMapErrorReport MeasureFieldMapError(const FieldMap& map, const FieldMapErrorOptions& options);

// Builds maps of `magnet` over `grid` (grid.step ignored) at each of `steps` and measures each one:
// the error as a function of step. An invalid spec for some step gives that entry samples = 0.
std::vector<FieldMapErrorReport> MeasureFieldMapErrorVsStep(const CylinderMagnet& magnet,
                                                            const FieldMapGridSpec& grid,
                                                            const std::vector<double>& steps,
                                                            const FieldMapErrorOptions& options);

}  // namespace capsim::magnetics
