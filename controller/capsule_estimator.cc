// Capsule pose from two Hall triplets, an IMU and the EPM pose (see capsule_estimator.h).
//
// Joint solve. Unknowns x = (p, psi): p = p_ECm_E, the capsule magnet centre from the EPM centre
// in E, and psi, a rotation about Wz applied to the orientation prior. With R_W(psi) = Rz(psi)
// R_WC, v_k = R_W(psi) p_CmHk (triplet offset, W) and w_k = R_W(psi) b_k (its field, W):
//   r_k = B_E(p + R_EW v_k) - R_EW w_k
//   dr_k/dp   = G_k                                   (G_k = dB_E/dp at the triplet)
//   dr_k/dpsi = G_k R_EW (Wz x v_k) - R_EW (Wz x w_k)  (d/dpsi Rz(psi) u = Wz x Rz(psi) u)
// Gauss-Newton: (J^T J) dx = -J^T r, step halved until |r| falls. At the solution, with white field
// noise sigma per axis, cov(x) = sigma^2 (J^T J)^-1 (tests/controller/estimator_test.cc checks the
// Jacobian against central differences).
//
// Map model in Cartesian form, from the interpolant's (B_rho, B_z)(rho, |z|) and its derivatives:
// B = B_rho e_rho + B_z Ez with e_rho = (c, s, 0), c = x / rho, s = y / rho; de_rho/dx = s (s, -c,
// 0) / rho, de_rho/dy = c (-s, c, 0) / rho; and the mirror B_rho(rho, -z) = -B_rho(rho, z),
// B_z(rho, -z) = B_z(rho, z).
#include "controller/capsule_estimator.h"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "magnetics/cylinder_field.h"

namespace capsim::controller {
namespace {

// A field error floor relative to |b| for the observability test when field_noise = 0 (a
// noise-free simulation): double rounding of R_EC b and the model is ~1e-15 |b|; 1e-9 keeps the
// test meaningful (a truly unobservable direction still has an infinite or ~1e8 m std).
constexpr double kFieldNoiseFloor = 1e-9;
constexpr int kMaxHalvings = 30;

bool AllFinite(const SensorFrame& f) {
  if (!std::isfinite(f.time) || !f.accel_I.allFinite() || !f.gyro_I.allFinite()) return false;
  for (const Eigen::Vector3d& b : f.B_Hk)
    if (!b.allFinite()) return false;
  return true;
}

// TRIAD: the rotation taking (u1, u2) in C onto (w1, w2) in W, u1 <-> w1 exactly. False when
// either pair is (nearly) parallel.
bool Triad(const Eigen::Vector3d& u1, const Eigen::Vector3d& u2, const Eigen::Vector3d& w1,
           const Eigen::Vector3d& w2, Eigen::Matrix3d* R_WC) {
  const Eigen::Vector3d t1 = u1.normalized(), s1 = w1.normalized();
  Eigen::Vector3d t2 = t1.cross(u2), s2 = s1.cross(w2);
  if (!(t2.norm() > 1e-6 * u2.norm()) || !(s2.norm() > 1e-6 * w2.norm())) return false;
  t2.normalize();
  s2.normalize();
  Eigen::Matrix3d T, S;
  T << t1, t2, t1.cross(t2);
  S << s1, s2, s1.cross(s2);
  *R_WC = S * T.transpose();
  return true;
}

Eigen::Matrix3d RotZ(double psi) {
  return Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Largest eigenvalue of the inverse of the leading n x n block of N (n = 3 or 4) restricted to
// the position (first three) coordinates, and the inverse's (3, 3) entry; infinite when singular.
void CovarianceScales(const Eigen::Matrix4d& N, bool with_yaw, double* pos_scale,
                      double* yaw_scale) {
  const double inf = std::numeric_limits<double>::infinity();
  *pos_scale = inf;
  *yaw_scale = inf;
  if (with_yaw) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(N);
    const Eigen::Vector4d l = es.eigenvalues();
    if (!(l.minCoeff() > 1e-14 * l.maxCoeff()) || !(l.maxCoeff() > 0)) return;
    const Eigen::Matrix4d Ninv =
        es.eigenvectors() * l.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ep(Ninv.topLeftCorner<3, 3>());
    *pos_scale = ep.eigenvalues().maxCoeff();
    *yaw_scale = Ninv(3, 3);
  } else {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(N.topLeftCorner<3, 3>());
    const Eigen::Vector3d l = es.eigenvalues();
    if (!(l.minCoeff() > 1e-14 * l.maxCoeff()) || !(l.maxCoeff() > 0)) return;
    *pos_scale = 1.0 / l.minCoeff();
  }
}

}  // namespace

const char* LocalizationMethodName(LocalizationMethod method) {
  return method == LocalizationMethod::kFieldMap ? "field-map" : "dipole-inversion";
}

const char* EstimatorStatusName(EstimatorStatus status) {
  switch (status) {
    case EstimatorStatus::kOk:
      return "ok";
    case EstimatorStatus::kInvalidSample:
      return "invalid-sample";
    case EstimatorStatus::kSaturated:
      return "saturated";
    case EstimatorStatus::kWeakField:
      return "weak-field";
    case EstimatorStatus::kSingularPlane:
      return "singular-plane";
    case EstimatorStatus::kNoConvergence:
      return "no-convergence";
    case EstimatorStatus::kInvalidConfig:
      return "invalid-config";
  }
  return "unknown";
}

std::string ValidateCapsuleEstimatorParams(const CapsuleEstimatorParams& p) {
  const std::string at = "localization.sensors.";
  if (!magnetics::IsValid(p.epm)) return "epm: expected a valid magnet";
  for (int k = 0; k < kHallTriplets; ++k) {
    const HallMount& h = p.hall[k];
    const std::string w = at + "hall[" + std::to_string(k) + "]";
    if (!h.p_CH_C.allFinite() || !h.B_residual_H.allFinite())
      return w + ": expected a finite position and residual field";
    if (!h.R_CH.allFinite() ||
        !(h.R_CH.transpose() * h.R_CH - Eigen::Matrix3d::Identity()).isZero(1e-9) ||
        !(h.R_CH.determinant() > 0)) {
      return w + ": expected a rotation for its axes";
    }
  }
  if ((p.hall[0].p_CH_C - p.hall[1].p_CH_C).norm() < 1e-4)
    return at + "hall: expected the two triplets at least 0.1 mm apart";
  if (!p.R_CI.allFinite() ||
      !(p.R_CI.transpose() * p.R_CI - Eigen::Matrix3d::Identity()).isZero(1e-9) ||
      !(p.R_CI.determinant() > 0)) {
    return at + "imu: expected a rotation for its axes";
  }
  if (!p.p_CCm_C.allFinite()) return "capsule.magnet_offset: expected a finite vector";
  if (p.method == LocalizationMethod::kFieldMap) {
    const std::string e = magnetics::ValidateFieldMapSpec(p.epm, p.map_grid);
    if (!e.empty()) return at + "map: " + e;
  }
  std::string e;
  if (!p.localization.IsValid(&e)) return at + e;
  e = p.filter.Validate();
  if (!e.empty()) return at + e.substr(0);
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(p.mid_plane_width))
    return at + "filter.mid_plane_width: expected a finite fraction > 0";
  if (!positive(p.max_position_std)) return at + "max_position_std: expected a finite m > 0";
  if (!positive(p.max_yaw_std)) return at + "max_yaw_std: expected a finite rad > 0";
  if (!positive(p.max_relative_residual))
    return at + "max_relative_residual: expected a finite fraction > 0";
  if (p.max_iterations < 1 || p.max_iterations > 100)
    return at + "max_iterations: expected an integer in [1, 100]";
  if (!p.side_W.allFinite() || !(p.side_W.norm() > 0))
    return at + "side: expected a finite non-zero vector";
  if (!p.initial_quat_WC.coeffs().allFinite() || !(p.initial_quat_WC.norm() > 0))
    return at + "initial orientation: expected a non-zero quaternion";
  return "";
}

CapsuleEstimator::CapsuleEstimator(const CapsuleEstimatorParams& params)
    : params_(params), error_(ValidateCapsuleEstimatorParams(params)), filter_(params.filter) {
  if (error_.empty() && params_.method == LocalizationMethod::kFieldMap) {
    std::string why;
    if (!magnetics::BuildFieldMap(params_.epm, params_.map_grid, &map_, &why))
      error_ = "localization.sensors.map: " + why;
  }
  remanence_sign_ = params_.epm.remanence < 0 ? -1.0 : 1.0;
  for (int k = 0; k < kHallTriplets; ++k) p_CmH_C_[k] = params_.hall[k].p_CH_C - params_.p_CCm_C;
  out_.status = ok() ? EstimatorStatus::kNoConvergence : EstimatorStatus::kInvalidConfig;
}

void CapsuleEstimator::Reset() {
  initialized_ = false;
  has_position_ = false;
  yaw_locked_ = false;
  last_time_ = 0;
  filter_.Reset(params_.initial_quat_WC);
}

const CapsuleEstimate& CapsuleEstimator::Fail(EstimatorStatus status, const char* message) {
  out_.status = status;
  out_.message = message;
  return out_;
}

bool CapsuleEstimator::FieldModel(const Eigen::Vector3d& q, Eigen::Vector3d* B,
                                  Eigen::Matrix3d* G) const {
  if (params_.method == LocalizationMethod::kDipoleInversion) {
    if (!magnetics::IsFieldDefined(params_.epm, q)) return false;
    magnetics::CalcCylinderFieldAndGradient(params_.epm, q, B, G);
    return B->allFinite() && G->allFinite();
  }
  return CalcMapFieldAndGradient(map_, q, B, G);
}

bool CalcMapFieldAndGradient(const magnetics::FieldMap& map, const Eigen::Vector3d& q,
                             Eigen::Vector3d* B, Eigen::Matrix3d* G) {
  const double rho = std::hypot(q.x(), q.y());
  const double zs = q.z() < 0 ? -1.0 : 1.0;
  Eigen::Vector2d f;
  Eigen::Matrix2d d;
  if (map.LookupRhoZ(rho, std::fabs(q.z()), &f, &d) != magnetics::FieldMapStatus::kOk)
    return false;
  const double Br = zs * f[0], Bz = f[1];
  const double dBr_drho = zs * d(0, 0), dBr_dz = d(0, 1);
  const double dBz_drho = d(1, 0), dBz_dz = zs * d(1, 1);
  double c = 1, s = 0, Br_over_rho = dBr_drho;  // on the axis B_rho / rho -> dB_rho / drho
  if (rho > 1e-9) {
    c = q.x() / rho;
    s = q.y() / rho;
    Br_over_rho = Br / rho;
  }
  *B << Br * c, Br * s, Bz;
  *G << dBr_drho * c * c + Br_over_rho * s * s, (dBr_drho - Br_over_rho) * c * s, dBr_dz * c,
      (dBr_drho - Br_over_rho) * c * s, dBr_drho * s * s + Br_over_rho * c * c, dBr_dz * s,
      dBz_drho * c, dBz_drho * s, dBz_dz;
  return B->allFinite() && G->allFinite();
}

bool CapsuleEstimator::EvalJointResidual(const Eigen::Matrix3d& R_EW, const Eigen::Matrix3d& R_WC,
                                         const std::array<Eigen::Vector3d, kHallTriplets>& b_C,
                                         const Eigen::Vector3d& p, double psi,
                                         Eigen::Matrix<double, 6, 1>* r,
                                         Eigen::Matrix<double, 6, 4>* J) const {
  const Eigen::Vector3d Wz = Eigen::Vector3d::UnitZ();
  const Eigen::Matrix3d R = RotZ(psi) * R_WC;
  for (int k = 0; k < kHallTriplets; ++k) {
    const Eigen::Vector3d v = R * p_CmH_C_[k];
    const Eigen::Vector3d w = R * b_C[k];
    Eigen::Vector3d B;
    Eigen::Matrix3d G;
    if (!FieldModel(p + R_EW * v, &B, &G)) return false;
    r->segment<3>(3 * k) = B - R_EW * w;
    if (J) {
      J->block<3, 3>(3 * k, 0) = G;
      J->block<3, 1>(3 * k, 3) = G * (R_EW * Wz.cross(v)) - R_EW * Wz.cross(w);
    }
  }
  return true;
}

bool CapsuleEstimator::SolveJoint(const Eigen::Matrix3d& R_EW, const Eigen::Matrix3d& R_WC,
                                  const std::array<Eigen::Vector3d, kHallTriplets>& b_C,
                                  bool solve_yaw, Eigen::Vector3d* p_E, double* psi,
                                  Eigen::Matrix4d* N_out, double* residual,
                                  int* iterations) const {
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  using Matrix64d = Eigen::Matrix<double, 6, 4>;
  auto eval = [&](const Eigen::Vector3d& p, double ps, Vector6d* r, Matrix64d* J) {
    return EvalJointResidual(R_EW, R_WC, b_C, p, ps, r, J);
  };
  Vector6d r;
  Matrix64d J;
  *iterations = 0;
  if (!eval(*p_E, *psi, &r, &J)) return false;
  double f = r.squaredNorm();
  const double tol = params_.localization.position_tolerance;
  for (; *iterations < params_.max_iterations; ++*iterations) {
    Eigen::Vector4d dx = Eigen::Vector4d::Zero();
    if (solve_yaw) {
      const Eigen::Matrix4d N = J.transpose() * J;
      dx = -N.ldlt().solve(J.transpose() * r);
    } else {
      const Eigen::Matrix<double, 6, 3> Jp = J.leftCols<3>();
      const Eigen::Matrix3d N = Jp.transpose() * Jp;
      dx.head<3>() = -N.ldlt().solve(Jp.transpose() * r);
    }
    if (!dx.allFinite()) break;
    double lambda = 1;
    bool moved = false;
    for (int h = 0; h < kMaxHalvings; ++h, lambda *= 0.5) {
      const Eigen::Vector3d p_new = *p_E + lambda * dx.head<3>();
      const double psi_new = *psi + lambda * dx[3];
      Vector6d r_new;
      Matrix64d J_new;
      if (!eval(p_new, psi_new, &r_new, &J_new)) continue;
      const double f_new = r_new.squaredNorm();
      if (f_new <= f) {
        *p_E = p_new;
        *psi = psi_new;
        r = r_new;
        J = J_new;
        f = f_new;
        moved = true;
        break;
      }
    }
    // converged: the step moves the triplets by less than the tolerance
    const double reach = p_CmH_C_[0].norm() + p_CmH_C_[1].norm();
    if (!moved || lambda * (dx.head<3>().norm() + std::fabs(dx[3]) * reach) < tol) {
      ++*iterations;
      break;
    }
  }
  double b2 = 0;
  for (const Eigen::Vector3d& b : b_C) b2 += b.squaredNorm();
  *residual = std::sqrt(f / b2);
  N_out->setZero();
  *N_out = J.transpose() * J;
  return true;
}

bool CapsuleEstimator::TryYawSeed(double seed, const Eigen::Matrix3d& R_EW,
                                  const Eigen::Matrix3d& R_WC,
                                  const std::array<Eigen::Vector3d, kHallTriplets>& b_C,
                                  double sigma, Attempt* a) const {
  // initial guess: each triplet on its own, moved to the magnet centre, averaged
  const Eigen::Matrix3d R_WC_seed = RotZ(seed) * R_WC;
  const Eigen::Matrix3d R_EC = R_EW * R_WC_seed;
  LocalizationConfig per_triplet = params_.localization;
  per_triplet.sensor_range = 0;  // checked on the raw readings
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero(), p_any = Eigen::Vector3d::Zero();
  int n_ok = 0, n_any = 0;
  for (int k = 0; k < kHallTriplets; ++k) {
    FieldSample s;
    s.B_C = b_C[k];
    s.R_EC = R_EC;
    s.side_E = R_EW * params_.side_W;
    const LocalizationResult r = params_.method == LocalizationMethod::kFieldMap
                                     ? LocalizeOnFieldMap(map_, per_triplet, s)
                                     : LocalizeByDipoleInversion(params_.epm, per_triplet, s);
    if (seed == 0) a->triplet_status[k] = r.status;
    if (!HasEstimate(r.status)) continue;
    const Eigen::Vector3d p = r.p_EoQ_E - R_EC * p_CmH_C_[k];
    p_any += p;
    ++n_any;
    if (r.status == LocalizationStatus::kOk) p0 += p, ++n_ok;
  }
  if (n_ok > 0) {
    p0 /= n_ok;
  } else if (has_position_ && seed == 0) {
    p0 = last_p_ECm_E_;  // azimuths unobservable per triplet: start from the last solution
  } else if (n_any > 0) {
    p0 = p_any / n_any;
  } else {
    return false;
  }
  a->p0 = p0;
  a->p = p0;
  double psi = 0;
  Eigen::Matrix4d N;
  if (!SolveJoint(R_EW, R_WC_seed, b_C, true, &a->p, &psi, &N, &a->residual, &a->iterations)) {
    a->p = p0;
    a->residual = INFINITY;
    return seed == 0;  // the prior's start is still a start for the position-only solve
  }
  CovarianceScales(N, true, &a->pos_scale, &a->yaw_scale);
  a->psi = std::remainder(seed + psi, 2 * M_PI);
  a->yaw_ok = a->p.allFinite() && sigma * std::sqrt(a->yaw_scale) <= params_.max_yaw_std &&
              a->residual <= params_.max_relative_residual;
  return true;
}

const CapsuleEstimate& CapsuleEstimator::Step(const SensorFrame& frame,
                                              const Eigen::Isometry3d& X_WE) {
  if (!ok()) return Fail(EstimatorStatus::kInvalidConfig, "estimator: invalid parameters");
  out_.pose.time = frame.time;
  out_.mid_plane_weight = 0;
  if (!AllFinite(frame) || !X_WE.matrix().allFinite())
    return Fail(EstimatorStatus::kInvalidSample, "sensor frame: NaN or infinity in a reading");
  if (initialized_ && !(frame.time > last_time_))
    return Fail(EstimatorStatus::kInvalidSample, "sensor frame: time not increasing");

  std::array<Eigen::Vector3d, kHallTriplets> b_C;
  bool saturated = false;
  double b_min = std::numeric_limits<double>::infinity();
  Eigen::Vector3d b_sum = Eigen::Vector3d::Zero();
  const double range = params_.localization.sensor_range;
  for (int k = 0; k < kHallTriplets; ++k) {
    const HallMount& h = params_.hall[k];
    saturated = saturated || frame.hall_saturated[k] ||
                (range > 0 && frame.B_Hk[k].cwiseAbs().maxCoeff() >= range);
    b_C[k] = h.R_CH * (frame.B_Hk[k] - h.B_residual_H);
    b_min = std::min(b_min, b_C[k].norm());
    b_sum += b_C[k];
  }
  const Eigen::Vector3d f_C = params_.R_CI * frame.accel_I;
  const Eigen::Vector3d omega_C = params_.R_CI * frame.gyro_I;
  const Eigen::Matrix3d R_WE = X_WE.linear();
  const Eigen::Matrix3d R_EW = R_WE.transpose();
  const bool field_usable = !saturated && b_min >= params_.localization.min_field && b_min > 0;

  const double dt = initialized_ ? frame.time - last_time_ : 0.0;
  if (!initialized_) {
    Eigen::Matrix3d R_WC;
    if (params_.initialize_from_first_sample && field_usable &&
        Triad(f_C, b_sum, Eigen::Vector3d::UnitZ(), -remanence_sign_ * R_WE.col(2), &R_WC)) {
      filter_.Reset(Eigen::Quaterniond(R_WC));
    } else {
      filter_.Reset(params_.initial_quat_WC);
    }
    initialized_ = true;
  }
  last_time_ = frame.time;

  // no usable field: the filter still integrates the IMU (gravity keeps the tilt)
  if (!field_usable) {
    filter_.Update(dt, omega_C, f_C, nullptr);
    out_.quat_WC = filter_.quat_WC();
    if (saturated) {
      return Fail(EstimatorStatus::kSaturated,
                  "sensor frame: a Hall triplet is at its range limit (field clipped)");
    }
    return Fail(EstimatorStatus::kWeakField,
                "sensor frame: EPM field below localization min_field, too weak to localize");
  }

  const Eigen::Quaterniond prior = filter_.Predict(dt, omega_C);
  const Eigen::Matrix3d R_WC = prior.toRotationMatrix();
  const HeadingReference mid_plane = MidPlaneHeadingReference(
      b_sum, filter_.quat_WC(), R_WE, params_.side_W, remanence_sign_, params_.mid_plane_width);

  const double sigma = std::fmax(params_.localization.field_noise,
                                 kFieldNoiseFloor * b_sum.norm() / kHallTriplets);
  // Tracking: one attempt from the prior's yaw. Acquisition (no locked yaw yet, or the attempt
  // failed): also from seven other yaw seeds 45 deg apart, keeping the best match, so that a
  // heading far off (unknown initial orientation, a start off the mid-plane) is found.
  Attempt best;
  const bool found = TryYawSeed(0.0, R_EW, R_WC, b_C, sigma, &best);
  bool any = found;
  if (!(found && best.yaw_ok)) {
    for (int i = 1; i < 8; ++i) {
      Attempt a;
      if (!TryYawSeed(i * M_PI / 4, R_EW, R_WC, b_C, sigma, &a)) continue;
      if (!any || (a.yaw_ok && (!best.yaw_ok || a.residual < best.residual))) best = a;
      any = true;
    }
  }
  if (!any) {
    filter_.Update(dt, omega_C, f_C, &mid_plane);
    out_.quat_WC = filter_.quat_WC();
    return Fail(EstimatorStatus::kNoConvergence,
                "localization: no triplet's field matches the EPM model");
  }
  Eigen::Vector3d p = best.p;
  double psi = best.psi, residual = best.residual;
  double pos_scale = best.pos_scale, yaw_scale = best.yaw_scale;
  int iterations = best.iterations;
  bool solved = true;
  out_.yaw_solved = best.yaw_ok;
  if (!out_.yaw_solved) {
    // heading from the filter alone: position only, from the prior's attempt's start
    p = best.p0;
    psi = 0;
    Eigen::Matrix4d N;
    solved = SolveJoint(R_EW, R_WC, b_C, false, &p, &psi, &N, &residual, &iterations);
    pos_scale = INFINITY;
    if (solved) CovarianceScales(N, false, &pos_scale, &yaw_scale);
    yaw_scale = INFINITY;
  }
  out_.position_std = sigma * std::sqrt(pos_scale);
  out_.yaw_std = sigma * std::sqrt(yaw_scale);
  out_.yaw_correction = psi;
  out_.relative_residual = residual;
  out_.iterations = iterations;

  // heading term: the solved yaw (a virtual compass on the horizontal Wx) or the paper's
  HeadingReference heading = mid_plane;
  if (out_.yaw_solved) {
    const Eigen::Matrix3d R_star = RotZ(psi) * R_WC;
    heading.measured_C = R_star.transpose() * Eigen::Vector3d::UnitX();
    heading.reference_W = Eigen::Vector3d::UnitX();
    heading.weight = 1;
  } else {
    out_.mid_plane_weight = mid_plane.weight;
  }
  if (out_.yaw_solved && !yaw_locked_) {
    // acquisition: the heading has just been found; start the filter there instead of letting a
    // large error decay at k_p
    filter_.SetOrientation(Eigen::Quaterniond(RotZ(psi) * filter_.quat_WC().toRotationMatrix()));
  }
  yaw_locked_ = out_.yaw_solved;
  filter_.Update(dt, omega_C, f_C, &heading);
  out_.quat_WC = filter_.quat_WC();

  for (int k = 0; k < kHallTriplets; ++k) out_.triplet_status[k] = best.triplet_status[k];
  if (!solved || !p.allFinite()) {
    return Fail(EstimatorStatus::kNoConvergence,
                "localization: the joint solve left the model's domain");
  }
  if (!(out_.position_std <= params_.max_position_std)) {
    return Fail(EstimatorStatus::kSingularPlane,
                "localization: position unobservable (triplets in the EPM's mid-plane)");
  }
  if (!(residual <= params_.max_relative_residual)) {
    return Fail(EstimatorStatus::kNoConvergence,
                "localization: no position matches the measured field (orientation not settled?)");
  }
  last_p_ECm_E_ = p;
  has_position_ = true;
  out_.pose.p_c = X_WE.translation() + R_WE * p;
  out_.pose.h_c = out_.quat_WC * Eigen::Vector3d::UnitZ();
  out_.status = EstimatorStatus::kOk;
  out_.message = "";
  return out_;
}

}  // namespace capsim::controller
