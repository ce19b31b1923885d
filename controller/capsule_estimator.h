#pragma once
// The capsule pose estimator of the sensors mode (paper Section II-A; docs/controller.md):
// one raw SensorFrame (two Hall triplets, a 6-axis IMU) plus the EPM pose from forward kinematics
// in, a PoseMeasurement (capsule magnet centre and heading, W) and a status out. Per sample:
//   1. validate (finite, time increasing, saturation flags and range); Hall readings minus the
//      capsule magnet's own (calibrated) field at each triplet, rotated into C; IMU into C.
//   2. orientation prior: the complementary filter's estimate propagated by the gyro over dt.
//   3. position: each triplet localized on its own (eqs. 1-2; the paper's field-map search, or the
//      closed-form dipole inversion + Newton on the exact model: `method`) as the initial guess,
//      then one Gauss-Newton solve over both triplets (6 field components) for the capsule magnet
//      centre and a yaw correction psi about Wz, on the same model:
//        r_k = B_E(p + R_EC(psi) p_CmHk) - R_EC(psi) b_k,  R_EC(psi) = R_EW Rz(psi) R_WC_prior
//      The two triplets sit at different points of the capsule, so the field's gradient across
//      them fixes the heading that one field vector and gravity leave free (one field vector
//      alone is matched by a one-parameter family of yaw and position). Its covariance
//      field_noise^2 (J^T J)^-1 says whether position and yaw are observable: position not
//      observable is kSingularPlane (both triplets in the EPM's mid-plane: moving along the
//      azimuth changes nothing); yaw not observable drops psi (held at 0) from the solve.
//   4. filter update: gravity plus a heading term, from the solved yaw when it is observable,
//      else the paper's mid-plane term (controller/complementary_filter.h).
// The pose measurement's heading is the filter's Cz; its position the solve's. Any status other
// than kOk means "do not control on this sample": ControlNode then holds the arm.
// Construction (which builds the field map for the map method) allocates; Step does not, except
// that a failing per-triplet solve formats its message. Never throws.
#include <array>
#include <cmath>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "controller/complementary_filter.h"
#include "controller/control_loop.h"
#include "controller/field_localization.h"
#include "controller/sensor_frame.h"
#include "magnetics/cylinder_magnet.h"
#include "magnetics/field_map.h"

namespace capsim::controller {

enum class LocalizationMethod { kFieldMap, kDipoleInversion };
const char* LocalizationMethodName(LocalizationMethod method);  // "field-map", "dipole-inversion"

enum class EstimatorStatus {
  kOk,
  kInvalidSample,   // NaN/infinity in the frame or the EPM pose, or time not increasing
  kSaturated,       // a Hall triplet at its range limit: the field is clipped
  kWeakField,       // |B| below localization.min_field: too far from the EPM
  kSingularPlane,   // position not observable (position std above max_position_std)
  kNoConvergence,   // no position matches the field (residual above max_relative_residual)
  kInvalidConfig,   // the estimator was built from invalid parameters
};
const char* EstimatorStatusName(EstimatorStatus status);

// A Hall triplet's mounting: its axes H and position in the capsule frame C, and the field of the
// capsule's own magnet there (calibrated at assembly; subtracted from every reading).
struct HallMount {
  Eigen::Vector3d p_CH_C = Eigen::Vector3d::Zero();          // m, from the C origin (the COM)
  Eigen::Matrix3d R_CH = Eigen::Matrix3d::Identity();        // H axes in C
  Eigen::Vector3d B_residual_H = Eigen::Vector3d::Zero();    // T, in H
};

struct CapsuleEstimatorParams {
  magnetics::CylinderMagnet epm = magnetics::kPaperEpm;
  std::array<HallMount, kHallTriplets> hall;
  Eigen::Matrix3d R_CI = Eigen::Matrix3d::Identity();   // IMU axes in C
  Eigen::Vector3d p_CCm_C = Eigen::Vector3d::Zero();    // capsule magnet centre from the C origin, m
  LocalizationMethod method = LocalizationMethod::kDipoleInversion;
  magnetics::FieldMapGridSpec map_grid{0.3, 0.3, 0.002};  // m; the map method's grid
  // per-triplet solve: min_field (T), sensor_range (T, 0 = none), field_noise (T, 1-sigma per
  // axis: also the noise of the joint solve's covariance) ...
  LocalizationConfig localization;
  ComplementaryFilterParams filter;
  double mid_plane_width = 0.2;        // dimensionless, > 0 (complementary_filter.h)
  double max_position_std = 0.005;     // m, > 0: above it kSingularPlane
  double max_yaw_std = 0.02;           // rad, > 0: above it psi is not solved for
  double max_relative_residual = 0.02; // > 0: joint-solve residual / |b| above it kNoConvergence
  int max_iterations = 10;             // Gauss-Newton iterations, [1, 100]
  Eigen::Vector3d side_W = -Eigen::Vector3d::UnitZ();  // the capsule's side of the EPM (below)
  // true: the first valid sample sets the orientation from gravity and the mid-plane field
  // direction (TRIAD); false: the filter starts from initial_quat_WC and must converge.
  bool initialize_from_first_sample = true;
  Eigen::Quaterniond initial_quat_WC = Eigen::Quaterniond::Identity();
};

// "" when usable, else a one-line reason naming the field ("localization.sensors.max_yaw_std:
// expected ...").
std::string ValidateCapsuleEstimatorParams(const CapsuleEstimatorParams& params);

struct CapsuleEstimate {
  EstimatorStatus status = EstimatorStatus::kInvalidConfig;
  const char* message = "";            // one line naming the cause; static storage
  PoseMeasurement pose;                // valid when status == kOk (time = frame time)
  Eigen::Quaterniond quat_WC = Eigen::Quaterniond::Identity();  // filter's orientation
  double position_std = 0;             // m, largest 1-sigma of the position (field_noise based)
  double yaw_std = 0;                  // rad, 1-sigma of psi (infinite when not solved)
  double yaw_correction = 0;           // psi, rad
  bool yaw_solved = false;
  double relative_residual = 0;        // joint-solve residual / |b|
  double mid_plane_weight = 0;         // the paper's heading-term weight this sample (0 if unused)
  int iterations = 0;
  LocalizationStatus triplet_status[kHallTriplets] = {LocalizationStatus::kOk,
                                                      LocalizationStatus::kOk};
};

// The map model in Cartesian form: B (T) and its gradient G(i, j) = dB_i/dp_j (T/m) in E at
// p_EoQ_E, from the map's bicubic interpolant and the axial symmetry. False outside the map or in an
// excluded cell. Never allocates.
bool CalcMapFieldAndGradient(const magnetics::FieldMap& map, const Eigen::Vector3d& p_EoQ_E,
                             Eigen::Vector3d* B, Eigen::Matrix3d* G);

class CapsuleEstimator {
 public:
  explicit CapsuleEstimator(const CapsuleEstimatorParams& params);

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  const CapsuleEstimatorParams& params() const { return params_; }
  const magnetics::FieldMap& map() const { return map_; }

  // The joint solve's residual r (6) and Jacobian J = dr/d(p, psi) (6 x 4, may be null) at
  // (p = p_ECm_E, psi) for the corrected readings b_C (C) and the prior R_WC (header comment).
  // False where the model is undefined. Public for the derivative tests.
  bool EvalJointResidual(const Eigen::Matrix3d& R_EW, const Eigen::Matrix3d& R_WC,
                         const std::array<Eigen::Vector3d, kHallTriplets>& b_C,
                         const Eigen::Vector3d& p, double psi, Eigen::Matrix<double, 6, 1>* r,
                         Eigen::Matrix<double, 6, 4>* J) const;

  // Forgets the orientation, bias and last position.
  void Reset();

  // One sample. X_WE: EPM pose from forward kinematics of the measured joints.
  const CapsuleEstimate& Step(const SensorFrame& frame, const Eigen::Isometry3d& X_WE);
  const CapsuleEstimate& last() const { return out_; }

 private:
  const CapsuleEstimate& Fail(EstimatorStatus status, const char* message);
  // Field and gradient of the EPM at p_EoQ_E with the method's model; false where undefined.
  bool FieldModel(const Eigen::Vector3d& p_EoQ_E, Eigen::Vector3d* B, Eigen::Matrix3d* G) const;
  bool SolveJoint(const Eigen::Matrix3d& R_EW, const Eigen::Matrix3d& R_WC,
                  const std::array<Eigen::Vector3d, kHallTriplets>& b_C, bool solve_yaw,
                  Eigen::Vector3d* p_E, double* psi, Eigen::Matrix4d* N, double* residual,
                  int* iterations) const;

  // One joint solve whose orientation prior is turned by `seed` about Wz first.
  struct Attempt {
    Eigen::Vector3d p0 = Eigen::Vector3d::Zero();  // start (per-triplet solutions), p_ECm_E
    Eigen::Vector3d p = Eigen::Vector3d::Zero();   // solution, p_ECm_E
    double psi = 0;                                // total yaw correction (seed included), rad
    double residual = INFINITY;
    double pos_scale = INFINITY, yaw_scale = INFINITY;  // covariance / sigma^2
    int iterations = 0;
    bool yaw_ok = false;   // solved, yaw observable, residual within bound
    LocalizationStatus triplet_status[kHallTriplets] = {LocalizationStatus::kOk,
                                                        LocalizationStatus::kOk};
  };
  bool TryYawSeed(double seed, const Eigen::Matrix3d& R_EW, const Eigen::Matrix3d& R_WC,
                  const std::array<Eigen::Vector3d, kHallTriplets>& b_C, double sigma,
                  Attempt* a) const;

  CapsuleEstimatorParams params_;
  std::string error_;
  magnetics::FieldMap map_;
  ComplementaryFilter filter_;
  double remanence_sign_ = 1;
  bool initialized_ = false;
  double last_time_ = 0;
  bool has_position_ = false;
  bool yaw_locked_ = false;  // the last sample's yaw was solved
  Eigen::Vector3d last_p_ECm_E_ = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, kHallTriplets> p_CmH_C_;
  CapsuleEstimate out_;
};

}  // namespace capsim::controller
