// Damped least-squares IK of the EPM frame with joint limits (Levenberg-Marquardt; Nocedal &
// Wright, Numerical Optimization, ch. 10; Buss 2009, "Introduction to inverse kinematics with
// Jacobian transpose, pseudoinverse and damped least squares methods").
//
// Residual r(q), m rows, position in metres and angles weighted by the length L (m/rad):
//   r = [p_t - p_WEo(q);  L * e_theta],
//   5-DoF: e_theta = angle(Ez, ez_t) * unit(Ez x ez_t), the rotation that turns Ez onto the target
//   axis,
//          taken in the plane normal to Ez (basis u1, u2): the roll about Ez does not move Ez, so
//          the two rows are u_k^T (L J_omega), where J_omega is the angular half of
//          CalcEpmJacobian;
//   6-DoF: e_theta = log(R_t R_WE^T) (axis * angle), rows L J_omega.
// A step solves (Jt^T Jt + lambda^2 I) dq = Jt^T r over the joints not held at a bound (a joint at
// a limit whose step points outward is frozen and the step re-solved), is capped to max_step and
// clamped into the limits. A step that lowers |r|^2 is accepted and lambda shrinks (Gauss-Newton,
// quadratic convergence near the solution); otherwise lambda grows (gradient descent, short steps).
// When lambda exceeds kMaxDamping no step helps any more: a local minimum, reported as stalled.
#include "controller/inverse_kinematics.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace capsim::controller {
namespace {

constexpr double kMinDamping = 1e-12;  // m; keeps A positive definite when Jt loses rank
constexpr double kMaxDamping = 1e4;    // m; steps are ~|g| / lambda^2 < 1e-8 rad here: stalled
constexpr double kDampingDown = 1.0 / 3.0;
constexpr double kDampingUp = 4.0;

struct Target {  // validated, normalized
  Eigen::Vector3d p_WEo;
  Eigen::Vector3d ez_W;
  bool full_pose;
  Eigen::Matrix3d R_WE;
};

struct Evaluation {
  Eigen::VectorXd r;          // residual, m
  Eigen::MatrixXd Jt;         // d(-r)/dq = task Jacobian, m/rad
  double cost = 0;            // |r|^2, m^2
  double position_error = 0;  // m
  double angle_error = 0;     // rad
};

void Evaluate(const KinematicChain& chain, const Target& target, const IkOptions& options,
              const Eigen::VectorXd& q, bool with_jacobian, Evaluation* ev) {
  const Eigen::Isometry3d X_WE = CalcEpmPose(chain, q);
  const Eigen::Vector3d p_err = target.p_WEo - X_WE.translation();
  const double L = options.orientation_length;
  const int m = target.full_pose ? 6 : 5;
  ev->r.resize(m);
  ev->r.head<3>() = p_err;
  ev->position_error = p_err.norm();
  Eigen::MatrixXd J;
  if (with_jacobian) J = CalcEpmJacobian(chain, q);
  if (target.full_pose) {
    const Eigen::AngleAxisd err(target.R_WE * X_WE.linear().transpose());
    ev->angle_error = std::abs(err.angle());
    ev->r.tail<3>() = L * err.angle() * err.axis();
    if (with_jacobian) {
      ev->Jt = J;
      ev->Jt.bottomRows<3>() *= L;
    }
  } else {
    const Eigen::Vector3d ez = X_WE.linear().col(2);
    const Eigen::Vector3d c = ez.cross(target.ez_W);
    const double s = c.norm();
    const double angle = std::atan2(s, ez.dot(target.ez_W));
    const Eigen::Vector3d u1 = ez.unitOrthogonal();
    const Eigen::Vector3d u2 = ez.cross(u1);
    // antiparallel: any axis normal to ez turns it onto the target; u1 is one
    const Eigen::Vector3d axis = s > 1e-300 ? Eigen::Vector3d(c / s) : u1;
    const Eigen::Vector3d e_theta = angle * axis;
    ev->angle_error = angle;
    ev->r[3] = L * u1.dot(e_theta);
    ev->r[4] = L * u2.dot(e_theta);
    if (with_jacobian) {
      ev->Jt.resize(5, chain.dof());
      ev->Jt.topRows<3>() = J.topRows<3>();
      ev->Jt.row(3) = L * u1.transpose() * J.bottomRows<3>();
      ev->Jt.row(4) = L * u2.transpose() * J.bottomRows<3>();
    }
  }
  ev->cost = ev->r.squaredNorm();
}

bool Converged(const Evaluation& ev, const IkOptions& options) {
  return ev.position_error <= options.position_tolerance &&
         ev.angle_error <= options.angle_tolerance;
}

Eigen::VectorXd Clamp(const KinematicChain& chain, Eigen::VectorXd q) {
  for (int i = 0; i < chain.dof(); ++i) {
    q[i] = std::min(std::max(q[i], chain.joints[i].lower), chain.joints[i].upper);
  }
  return q;
}

// Radical inverse of k in base b, in [0, 1): the Halton sequence spreads restart seeds evenly and
// deterministically over the joint box.
double RadicalInverse(int k, int base) {
  double f = 1.0, x = 0.0;
  while (k > 0) {
    f /= base;
    x += f * (k % base);
    k /= base;
  }
  return x;
}

Eigen::VectorXd HaltonSeed(const KinematicChain& chain, int k) {
  static constexpr int kPrimes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53};
  constexpr int kNumPrimes = sizeof(kPrimes) / sizeof(kPrimes[0]);
  Eigen::VectorXd q(chain.dof());
  for (int i = 0; i < chain.dof(); ++i) {
    const RevoluteJoint& j = chain.joints[i];
    q[i] = j.lower + RadicalInverse(k, kPrimes[i % kNumPrimes]) * (j.upper - j.lower);
  }
  return q;
}

struct StartResult {
  IkStatus status;
  Eigen::VectorXd q;
  Evaluation ev;
  int iterations;
};

StartResult SolveFrom(const KinematicChain& chain, const Target& target, const IkOptions& options,
                      const Eigen::VectorXd& seed) {
  const int n = chain.dof();
  StartResult out{IkStatus::kMaxIterations, Clamp(chain, seed), Evaluation(), 0};
  Evaluate(chain, target, options, out.q, true, &out.ev);
  double lambda = options.initial_damping;
  Evaluation trial;
  Eigen::VectorXd dq(n);
  Eigen::MatrixXd A(n, n);
  Eigen::VectorXd g(n);
  std::vector<bool> frozen(n);
  while (out.iterations < options.max_iterations) {
    if (Converged(out.ev, options)) {
      out.status = IkStatus::kConverged;
      return out;
    }
    ++out.iterations;
    // step over the free joints; freeze those pushing out through a limit, re-solve
    std::fill(frozen.begin(), frozen.end(), false);
    for (int pass = 0; pass <= n; ++pass) {
      Eigen::MatrixXd Jf = out.ev.Jt;
      for (int i = 0; i < n; ++i) {
        if (frozen[i]) Jf.col(i).setZero();
      }
      A.noalias() = Jf.transpose() * Jf;
      A.diagonal().array() += lambda * lambda;
      g.noalias() = Jf.transpose() * out.ev.r;
      dq = A.ldlt().solve(g);
      bool changed = false;
      for (int i = 0; i < n; ++i) {
        const RevoluteJoint& j = chain.joints[i];
        if (!frozen[i] &&
            ((out.q[i] <= j.lower && dq[i] < 0) || (out.q[i] >= j.upper && dq[i] > 0))) {
          frozen[i] = true;
          changed = true;
        }
      }
      if (!changed) break;
    }
    const double largest = dq.cwiseAbs().maxCoeff();
    if (largest > options.max_step) dq *= options.max_step / largest;
    const Eigen::VectorXd q_trial = Clamp(chain, out.q + dq);
    Evaluate(chain, target, options, q_trial, false, &trial);
    if (trial.cost < out.ev.cost) {
      out.q = q_trial;
      Evaluate(chain, target, options, out.q, true, &out.ev);
      lambda = std::max(lambda * kDampingDown, kMinDamping);
    } else {
      lambda *= kDampingUp;
      if (lambda > kMaxDamping || largest == 0) {
        out.status = IkStatus::kStalled;
        return out;
      }
    }
  }
  out.status = Converged(out.ev, options) ? IkStatus::kConverged : IkStatus::kMaxIterations;
  return out;
}

bool AllFinite(const Eigen::MatrixXd& m) { return m.allFinite(); }

}  // namespace

std::string ValidateIkOptions(const IkOptions& o) {
  auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  if (o.max_iterations < 1) return "max_iterations: expected an integer >= 1";
  if (!positive(o.position_tolerance)) return "position_tolerance: expected a finite value > 0 (m)";
  if (!positive(o.angle_tolerance)) return "angle_tolerance: expected a finite value > 0 (rad)";
  if (!positive(o.orientation_length))
    return "orientation_length: expected a finite value > 0 (m/rad)";
  if (!positive(o.initial_damping)) return "initial_damping: expected a finite value > 0 (m)";
  if (!positive(o.max_step)) return "max_step: expected a finite value > 0 (rad)";
  if (o.restarts < 0) return "restarts: expected an integer >= 0";
  return "";
}

const char* ToString(IkStatus status) {
  switch (status) {
    case IkStatus::kConverged:
      return "converged";
    case IkStatus::kMaxIterations:
      return "max iterations";
    case IkStatus::kStalled:
      return "stalled";
    case IkStatus::kInvalidInput:
      return "invalid input";
  }
  return "unknown";
}

IkResult SolveEpmIk(const KinematicChain& chain, const EpmTarget& target,
                    const Eigen::VectorXd& q_seed, const IkOptions& options) {
  IkResult result;
  auto invalid = [&](std::string message) {
    result.status = IkStatus::kInvalidInput;
    result.message = std::move(message);
    return result;
  };
  if (const std::string bad = ValidateIkOptions(options); !bad.empty())
    return invalid("IK options: " + bad);
  if (chain.dof() == 0) return invalid("IK: the chain has no joints");
  if (q_seed.size() != chain.dof()) {
    return invalid("IK: seed has " + std::to_string(q_seed.size()) + " joint angles, expected " +
                   std::to_string(chain.dof()));
  }
  if (!q_seed.allFinite()) return invalid("IK: seed is not finite");
  for (const RevoluteJoint& j : chain.joints) {
    if (!(std::isfinite(j.lower) && std::isfinite(j.upper) && j.lower <= j.upper)) {
      return invalid("IK: joint '" + j.name + "': expected finite limits with lower <= upper");
    }
  }
  Target t{target.p_WEo, target.ez_W, target.full_pose, target.R_WE};
  if (!AllFinite(t.p_WEo)) return invalid("IK: target position is not finite");
  if (t.full_pose) {
    const bool orthonormal =
        AllFinite(t.R_WE) &&
        (t.R_WE.transpose() * t.R_WE - Eigen::Matrix3d::Identity()).norm() < 1e-9 &&
        t.R_WE.determinant() > 0;
    if (!orthonormal) return invalid("IK: target R_WE is not a rotation matrix");
    t.ez_W = t.R_WE.col(2);
  } else {
    const double norm = t.ez_W.norm();
    if (!(std::isfinite(norm) && norm > 0))
      return invalid("IK: target axis ez_W must be finite and nonzero");
    t.ez_W /= norm;
  }

  StartResult best = SolveFrom(chain, t, options, q_seed);
  int starts = 1, iterations = best.iterations;
  for (int k = 1; k <= options.restarts && best.status != IkStatus::kConverged; ++k) {
    StartResult next = SolveFrom(chain, t, options, HaltonSeed(chain, k));
    ++starts;
    iterations += next.iterations;
    if (next.status == IkStatus::kConverged || next.ev.cost < best.ev.cost) best = std::move(next);
  }
  result.status = best.status;
  result.q = best.q;
  result.iterations = iterations;
  result.starts = starts;
  result.position_error = best.ev.position_error;
  result.angle_error = best.ev.angle_error;
  if (best.status != IkStatus::kConverged) {
    result.message = std::string("IK ") + ToString(best.status) + " after " +
                     std::to_string(iterations) + " iterations: position error " +
                     std::to_string(best.ev.position_error) + " m, angle error " +
                     std::to_string(best.ev.angle_error) + " rad";
  }
  return result;
}

}  // namespace capsim::controller
