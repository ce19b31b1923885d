// Field localization: (|b_rho|, b_z) -> (rho, |z|) by map search or dipole inversion, each refined
// by damped Newton steps on its model, then azimuth and hemisphere (see field_localization.h).
//
// Newton on F(x) = B_model(x) - t, x = (rho, z) in the quadrant, t the target: step
// dx = -J^-1 F with J the model's 2x2 Jacobian d(B_rho, B_z)/d(rho, z), halved until |F| falls and
// the point stays where the model is defined. The exact model's J comes from its gradient at (rho,
// 0, z) (dB_x/dx = dB_rho/drho there); the map's from its interpolant's derivatives. Where J is
// regular this converges quadratically; the line search keeps early steps from leaving the basin.
#include "controller/field_localization.h"

#include <cmath>

#include "controller/dipole_inversion.h"
#include "magnetics/cylinder_field.h"

namespace capsim::controller {
namespace {

// Rounding floor on the field's noise in the azimuth test: R_EC * B_C is good to ~1e-16 |b|, so a
// b_rho below ~1e-13 |b| is rounding, not signal, even in a noise-free simulation.
constexpr double kRoundoffFieldFraction = 1e-13;
constexpr int kMaxStepHalvings = 40;

// The measurement in E, reduced to the quadrant's target and the azimuth.
struct Target {
  double t_rho;  // signed as the model's B_rho in z >= 0: sign(Br) |b_rho|, T
  double t_z;    // b_z, T
  double norm;   // |b|, T
  double b_rho;  // |b_rho| = |(b_x, b_y)|, T
  double phi;    // azimuth of e_rho: atan2 of sign(Br) (b_y, b_x), rad
};

LocalizationResult Fail(LocalizationStatus status, const char* message) {
  LocalizationResult r;
  r.status = status;
  r.message = message;
  return r;
}

// Validates the sample and forms the target. Returns kOk or a failure result in *failure.
bool PrepareTarget(const LocalizationConfig& config, const FieldSample& sample, double remanence,
                   Target* target, LocalizationResult* failure) {
  if (!sample.B_C.allFinite() || !sample.R_EC.allFinite() || !sample.side_E.allFinite()) {
    *failure = Fail(LocalizationStatus::kNonFiniteInput,
                    "field sample: NaN or infinity in B_C, R_EC or side_E");
    return false;
  }
  if (config.sensor_range > 0 && sample.B_C.cwiseAbs().maxCoeff() >= config.sensor_range) {
    *failure = Fail(LocalizationStatus::kSaturated,
                    "field sample: a sensor axis is at its range limit; the field is clipped");
    return false;
  }
  const Eigen::Vector3d b_E = sample.R_EC * sample.B_C;
  const double norm = b_E.norm();
  if (!(norm >= config.min_field) || norm == 0) {
    *failure = Fail(LocalizationStatus::kWeakField,
                    "field sample: |B| below min_field, too weak to localize");
    return false;
  }
  const double sigma = remanence < 0 ? -1.0 : 1.0;
  target->b_rho = std::hypot(b_E.x(), b_E.y());
  target->t_rho = sigma * target->b_rho;
  target->t_z = b_E.z();
  target->norm = norm;
  target->phi = std::atan2(sigma * b_E.y(), sigma * b_E.x());
  return true;
}

// Azimuth, hemisphere and the singular-plane flag, from a converged (rho, |z|).
void Finish(const LocalizationConfig& config, const FieldSample& sample, const Target& t,
            double rho, double z_abs, LocalizationResult* r) {
  r->rho = rho;
  r->z_abs = z_abs;
  Eigen::Vector3d p(rho * std::cos(t.phi), rho * std::sin(t.phi), z_abs);
  // B(-p) = B(p): keep the image on the sensor's known side
  if (p.dot(sample.side_E) < 0) p = -p;
  r->p_EoQ_E = p;
  if (r->status != LocalizationStatus::kOk) return;
  const double noise = std::fmax(config.field_noise, kRoundoffFieldFraction * t.norm);
  // position error from the azimuth's uncertainty noise / |b_rho|, over the lever arm rho
  if (rho * noise > config.max_azimuth_error * t.b_rho) {
    r->status = LocalizationStatus::kSingularPlane;
    r->message =
        "localization: b_rho ~ 0 off the EPM axis (near its mid-plane): azimuth unobservable";
  }
}

// Damped Newton in (rho, z) on `model`, which evaluates (B_rho, B_z) and its 2x2 Jacobian at
// (rho, z) and returns false where it is undefined. Returns true when the step fell below the
// tolerance; *x holds the last iterate either way.
template <typename Model>
bool SolveNewton(const Model& model, const LocalizationConfig& config, const Target& t,
                 Eigen::Vector2d* x, double* residual, int* iterations) {
  const Eigen::Vector2d target(t.t_rho, t.t_z);
  Eigen::Vector2d B;
  Eigen::Matrix2d J;
  *residual = INFINITY;
  *iterations = 0;
  if (!model(*x, &B, &J)) return false;
  double f = (B - target).norm();
  for (*iterations = 0; *iterations < config.max_newton_iterations; ++*iterations) {
    const double det = J(0, 0) * J(1, 1) - J(0, 1) * J(1, 0);
    if (!(std::fabs(det) > 0) || !std::isfinite(det)) break;
    // 2x2 inverse by the adjugate
    const Eigen::Vector2d F = B - target;
    const Eigen::Vector2d dx(-(J(1, 1) * F[0] - J(0, 1) * F[1]) / det,
                             -(-J(1, 0) * F[0] + J(0, 0) * F[1]) / det);
    double lambda = 1;
    bool moved = false;
    for (int h = 0; h < kMaxStepHalvings; ++h, lambda *= 0.5) {
      Eigen::Vector2d x_new = *x + lambda * dx;
      x_new = x_new.cwiseMax(0.0);  // stay in the quadrant
      Eigen::Vector2d B_new;
      Eigen::Matrix2d J_new;
      if (!model(x_new, &B_new, &J_new)) continue;
      const double f_new = (B_new - target).norm();
      if (f_new < f || f_new == 0) {
        const double step = (x_new - *x).norm();
        *x = x_new;
        B = B_new;
        J = J_new;
        f = f_new;
        moved = true;
        if (step < config.position_tolerance) {
          ++*iterations;
          *residual = f / t.norm;
          return true;
        }
        break;
      }
      if (lambda * dx.norm() < config.position_tolerance) break;
    }
    if (!moved) {
      // no decrease along the Newton direction at any length: at a root to rounding, or stuck
      *residual = f / t.norm;
      return f <= 1e-12 * t.norm;
    }
  }
  *residual = f / t.norm;
  return false;
}

}  // namespace

const char* LocalizationStatusName(LocalizationStatus status) {
  switch (status) {
    case LocalizationStatus::kOk:
      return "ok";
    case LocalizationStatus::kNonFiniteInput:
      return "non-finite input";
    case LocalizationStatus::kSaturated:
      return "saturated sensor";
    case LocalizationStatus::kWeakField:
      return "weak field";
    case LocalizationStatus::kOutsideMap:
      return "outside map";
    case LocalizationStatus::kNoConvergence:
      return "no convergence";
    case LocalizationStatus::kSingularPlane:
      return "singular plane";
  }
  return "unknown";
}

bool LocalizationConfig::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    *error = what;
    return false;
  };
  if (!(std::isfinite(min_field) && min_field >= 0))
    return bad("min_field: expected a finite T >= 0");
  if (!(std::isfinite(sensor_range) && sensor_range >= 0)) {
    return bad("sensor_range: expected a finite T >= 0 (0: no limit)");
  }
  if (!(std::isfinite(field_noise) && field_noise >= 0)) {
    return bad("field_noise: expected a finite T >= 0");
  }
  if (!(std::isfinite(max_azimuth_error) && max_azimuth_error > 0)) {
    return bad("max_azimuth_error: expected a finite m > 0");
  }
  if (!(std::isfinite(position_tolerance) && position_tolerance > 0)) {
    return bad("position_tolerance: expected a finite m > 0");
  }
  if (max_newton_iterations < 1 || max_newton_iterations > 1000) {
    return bad("max_newton_iterations: expected an integer in [1, 1000]");
  }
  if (!(std::isfinite(max_relative_residual) && max_relative_residual > 0)) {
    return bad("max_relative_residual: expected a finite number > 0");
  }
  error->clear();
  return true;
}

LocalizationResult LocalizeOnFieldMap(const magnetics::FieldMap& map,
                                      const LocalizationConfig& config, const FieldSample& sample) {
  if (map.empty()) return Fail(LocalizationStatus::kOutsideMap, "field map: empty map");
  Target t;
  LocalizationResult failure;
  if (!PrepareTarget(config, sample, map.magnet().remanence, &t, &failure)) return failure;

  // exhaustive search over the nodes outside the magnet that valid cells use
  const double R = map.magnet().radius;
  const double half_L = 0.5 * map.magnet().length;
  double best = INFINITY;
  int best_i = -1, best_j = -1;
  for (int j = 0; j < map.n_z(); ++j) {
    const bool above = map.z_at(j) > half_L;
    for (int i = 0; i < map.n_rho(); ++i) {
      if (!above && map.rho_at(i) <= R) continue;
      const double* n = map.node(i, j);
      const double d_rho = n[magnetics::kBrho] - t.t_rho;
      const double d_z = n[magnetics::kBz] - t.t_z;
      const double e = d_rho * d_rho + d_z * d_z;
      if (e < best && map.IsNodeUsed(i, j)) {
        best = e;
        best_i = i;
        best_j = j;
      }
    }
  }
  if (best_i < 0) return Fail(LocalizationStatus::kOutsideMap, "field map: no usable node");

  auto model = [&map](const Eigen::Vector2d& x, Eigen::Vector2d* B, Eigen::Matrix2d* J) {
    return map.LookupRhoZ(x[0], x[1], B, J) == magnetics::FieldMapStatus::kOk;
  };
  LocalizationResult r;
  Eigen::Vector2d x(map.rho_at(best_i), map.z_at(best_j));
  const bool converged = SolveNewton(model, config, t, &x, &r.relative_residual, &r.iterations);
  r.status = LocalizationStatus::kOk;
  if (r.relative_residual > config.max_relative_residual) {
    return Fail(LocalizationStatus::kOutsideMap,
                "field map: no point of the map matches the measured field");
  }
  if (!converged) {
    r.status = LocalizationStatus::kNoConvergence;
    r.message = "field map: Newton refinement did not reach position_tolerance";
  }
  Finish(config, sample, t, x[0], x[1], &r);
  return r;
}

LocalizationResult LocalizeByDipoleInversion(const magnetics::CylinderMagnet& epm,
                                             const LocalizationConfig& config,
                                             const FieldSample& sample) {
  if (!magnetics::IsValid(epm)) {
    return Fail(LocalizationStatus::kNonFiniteInput, "epm: invalid magnet");
  }
  Target t;
  LocalizationResult failure;
  if (!PrepareTarget(config, sample, epm.remanence, &t, &failure)) return failure;
  Eigen::Vector2d x;
  const double sigma = epm.remanence < 0 ? -1.0 : 1.0;
  // B is linear in Br: invert the field of |m| for sigma * b, whose B_rho in z >= 0 is |b_rho|
  if (!InvertDipoleFieldRhoZ(std::fabs(magnetics::DipoleMomentMagnitude(epm)), t.b_rho,
                             sigma * t.t_z, &x[0], &x[1])) {
    return Fail(LocalizationStatus::kWeakField, "dipole inversion: zero field");
  }
  auto model = [&epm](const Eigen::Vector2d& x, Eigen::Vector2d* B, Eigen::Matrix2d* J) {
    const Eigen::Vector3d p(x[0], 0, x[1]);
    if (!magnetics::IsFieldDefined(epm, p)) return false;
    Eigen::Vector3d B3;
    Eigen::Matrix3d G;
    magnetics::CalcCylinderFieldAndGradient(epm, p, &B3, &G);
    *B = Eigen::Vector2d(B3.x(), B3.z());
    *J << G(0, 0), G(0, 2), G(2, 0), G(2, 2);
    return B->allFinite() && J->allFinite();
  };
  LocalizationResult r;
  const bool converged = SolveNewton(model, config, t, &x, &r.relative_residual, &r.iterations);
  r.status = LocalizationStatus::kOk;
  if (!converged || r.relative_residual > config.max_relative_residual) {
    r.status = LocalizationStatus::kNoConvergence;
    r.message = "dipole inversion: Newton refinement on the exact model did not converge";
  }
  Finish(config, sample, t, x[0], x[1], &r);
  return r;
}

}  // namespace capsim::controller
