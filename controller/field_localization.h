#pragma once
// Magnetic localization (paper eqs. 1-2, docs/controller.md): the position of a field sensor
// relative to the EPM from the EPM field it measures. Two solvers behind one result type:
//   LocalizeOnFieldMap: the paper's method. Search a field map (magnetics/field_map.h) over its
//     one (rho, z) quadrant for the node whose (B_rho, B_z) best matches (|b_rho|, b_z), then
//     refine by Newton steps on the map's bicubic interpolant.
//   LocalizeByDipoleInversion: closed-form dipole inversion (controller/dipole_inversion.h),
//     refined by Newton steps on the exact cylinder model (magnetics/cylinder_field.h). Faster.
// Both then take the azimuth from atan2(b_y, b_x) and resolve the point reflection p <-> -p (the
// axisymmetric field of an axial cylinder is even, B(-p) = B(p)) by the known side of the EPM.
//
// Why (|b_rho|, b_z) determines (rho, |z|): in z >= 0 outside the magnet B_rho >= 0 (field lines
// leave the upper face and spread out; tests/controller/localization_test.cc checks it over the
// workspace), and the point dipole's map (r, theta) -> (|B|, B_z / |B|) is one-to-one, which the
// finite cylinder keeps outside the magnet.
//
// Frames: E is the EPM frame (origin at its centre, Ez along its magnetization), C the capsule (or
// sensor) frame. The sensor point Q is what is located; offsets to the capsule centre are the
// caller's. Never throws; a solve allocates nothing unless it fails (its message).
#include <Eigen/Core>
#include <string>

#include "magnetics/cylinder_magnet.h"
#include "magnetics/field_map.h"

namespace capsim::controller {

enum class LocalizationStatus {
  kOk,
  kNonFiniteInput,  // NaN or infinity in the field sample, the rotation or the side vector
  kSaturated,       // a sensor component at or beyond the sensor's range: the field is clipped
  kWeakField,       // |B| below min_field: too far from the EPM (or too noisy) to localize
  kOutsideMap,      // map solver: no map point matches within max_relative_residual
  kNoConvergence,   // Newton refinement missed its tolerance; the estimate is flagged, not held
  kSingularPlane,   // near the EPM's mid-plane off the axis, b_rho ~ 0: azimuth unobservable
};
const char* LocalizationStatusName(LocalizationStatus status);

// True when the result carries a position (possibly flagged): kOk, kNoConvergence, kSingularPlane.
// Otherwise the caller holds its previous estimate.
inline bool HasEstimate(LocalizationStatus status) {
  return status == LocalizationStatus::kOk || status == LocalizationStatus::kNoConvergence ||
         status == LocalizationStatus::kSingularPlane;
}

// Constant parameters, validated once with IsValid.
struct LocalizationConfig {
  double min_field = 5e-4;  // T; |B| below this is kWeakField (10x the Earth's field)
  double sensor_range = 0;  // T per sensor axis; |B_C,i| >= this is kSaturated; 0 = no limit
  double field_noise = 0;   // T, 1-sigma per axis: sets when the azimuth counts as unobservable
  double max_azimuth_error = 1e-3;   // m; rho * noise / |b_rho| above this flags kSingularPlane
  double position_tolerance = 1e-9;  // m; Newton stops when its step is below this
  int max_newton_iterations = 20;    // per solve
  // relative residual |B_model - b| / |b| above which a refined estimate is no match: the map
  // solver reports kOutsideMap, the exact one kNoConvergence
  double max_relative_residual = 1e-3;
  // True when usable; else false with a one-line reason naming the field in *error.
  bool IsValid(std::string* error) const;
};

// One sample of the EPM field at the sensor.
struct FieldSample {
  Eigen::Vector3d B_C = Eigen::Vector3d::Zero();  // measured EPM field, in C (T)
  // orientation of C in E: R_EW (arm kinematics) times R_WC (orientation estimate)
  Eigen::Matrix3d R_EC = Eigen::Matrix3d::Identity();
  // any vector in E pointing into the half-space that holds the sensor (e.g. R_EW * -Wz)
  Eigen::Vector3d side_E = -Eigen::Vector3d::UnitZ();
};

struct LocalizationResult {
  LocalizationStatus status = LocalizationStatus::kNonFiniteInput;
  std::string message;                                // one line when status != kOk
  Eigen::Vector3d p_EoQ_E = Eigen::Vector3d::Zero();  // sensor position in E (m), if HasEstimate
  double rho = 0;                                     // m, cylindrical radius of the estimate
  double z_abs = 0;                                   // m, |z| of the estimate
  double relative_residual = 0;  // |B_model(estimate) - b| / |b| in (rho, z) components
  int iterations = 0;            // Newton iterations used
};

// The paper's map search plus Newton on the interpolant. The capsule cannot be inside the EPM, so
// only map nodes outside the magnet are searched.
LocalizationResult LocalizeOnFieldMap(const magnetics::FieldMap& map,
                                      const LocalizationConfig& config, const FieldSample& sample);

// Dipole inversion plus Newton on the exact cylinder field of `epm`.
LocalizationResult LocalizeByDipoleInversion(const magnetics::CylinderMagnet& epm,
                                             const LocalizationConfig& config,
                                             const FieldSample& sample);

}  // namespace capsim::controller
