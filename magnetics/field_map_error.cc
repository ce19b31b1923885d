// Measured interpolation error of a field map (see field_map_error.h for the definition).
#include "magnetics/field_map_error.h"

#include <cmath>
#include <new>
#include <string>

#include "magnetics/cylinder_field.h"

namespace capsim::magnetics {

double DistanceToSideWall(const CylinderMagnet& magnet, double rho, double z) {
  const double d_rho = rho - magnet.radius;
  const double d_z = std::fmax(0.0, std::fabs(z) - 0.5 * magnet.length);
  return std::sqrt(d_rho * d_rho + d_z * d_z);
}

FieldMapErrorReport MeasureFieldMapError(const FieldMap& map, const FieldMapErrorOptions& options) {
  FieldMapErrorReport report;
  report.step = map.step();
  report.clearance = options.clearance;
  const int n = options.samples_per_cell_axis;
  if (map.empty() || n < 1) return report;
  const double h = map.step();
  double sum_sq = 0;
  for (int j = 0; j + 1 < map.n_z(); ++j) {
    for (int i = 0; i + 1 < map.n_rho(); ++i) {
      if (!map.IsCellValid(i, j)) continue;
      for (int kz = 0; kz < n; ++kz) {
        const double z = map.z_at(j) + h * (kz + 0.5) / n;
        for (int kr = 0; kr < n; ++kr) {
          const double rho = map.rho_at(i) + h * (kr + 0.5) / n;
          if (DistanceToSideWall(map.magnet(), rho, z) < options.clearance) continue;
          Eigen::Vector2d b_map;
          if (map.LookupRhoZ(rho, z, &b_map) != FieldMapStatus::kOk) continue;
          const Eigen::Vector2d b_exact = CalcCylinderFieldRhoZ(map.magnet(), rho, z);
          const double e = (b_map - b_exact).norm() / b_exact.norm();
          sum_sq += e * e;
          ++report.samples;
          // a NaN error (never expected) must surface as the worst, not be skipped by '>'
          if (!(e <= report.max_relative_error)) {
            report.max_relative_error = e;
            report.worst_rho = rho;
            report.worst_z = z;
          }
        }
      }
    }
  }
  if (report.samples > 0) report.rms_relative_error = std::sqrt(sum_sq / report.samples);
  return report;
}

std::vector<FieldMapErrorReport> MeasureFieldMapErrorVsStep(const CylinderMagnet& magnet,
                                                            const FieldMapGridSpec& grid,
                                                            const std::vector<double>& steps,
                                                            const FieldMapErrorOptions& options) {
  std::vector<FieldMapErrorReport> reports;
  try {
    reports.reserve(steps.size());
    for (double step : steps) {
      FieldMap map;
      std::string error;
      FieldMapGridSpec spec = grid;
      spec.step = step;
      if (BuildFieldMap(magnet, spec, &map, &error)) {
        reports.push_back(MeasureFieldMapError(map, options));
      } else {
        FieldMapErrorReport empty;
        empty.step = step;
        empty.clearance = options.clearance;
        reports.push_back(empty);
      }
    }
  } catch (const std::bad_alloc&) {
    // out of memory: return what was measured so far
  }
  return reports;
}

}  // namespace capsim::magnetics
