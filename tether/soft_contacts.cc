// Soft tether contacts solved in the backward-Euler articulated pass (model in soft_contacts.h).
#include "tether/soft_contacts.h"
#include "common/skew.h"
#include "tether/bullet_convert.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace capsim::tether {
namespace {
// DistanceSphereBox with the box's world -> box transform given (boxes are static: once per box).
// A sphere farther than skip_beyond gets its distance only (most pairs of the contact search: the
// normal and surface point would go unused).
SphereBoxDistance DistanceSphereBoxInBox(const ContactBox& box, const Eigen::Isometry3d& X_BW,
                                         const Eigen::Vector3d& centre_W, double radius,
                                         double skip_beyond = std::numeric_limits<double>::infinity()) {
  const Eigen::Vector3d p_B = X_BW * centre_W;
  const Eigen::Vector3d& h = box.half_extents;
  const Eigen::Vector3d q = p_B.cwiseAbs() - h;
  SphereBoxDistance out;
  Eigen::Vector3d n_B, surface_B;
  if (q.maxCoeff() > 0) {
    surface_B = p_B.cwiseMax(-h).cwiseMin(h);
    const Eigen::Vector3d diff = p_B - surface_B;
    const double d = diff.norm();
    out.distance = d - radius;
    if (out.distance > skip_beyond) return out;
    n_B = diff / d;
  } else {
    int axis = 0;
    q.maxCoeff(&axis);
    const double sign = p_B[axis] >= 0 ? 1.0 : -1.0;
    n_B = Eigen::Vector3d::Zero();
    n_B[axis] = sign;
    surface_B = p_B;
    surface_B[axis] = sign * h[axis];
    out.distance = q[axis] - radius;
  }
  out.normal_W = box.X_WB.linear() * n_B;
  out.surface_point_W = box.X_WB * surface_B;
  return out;
}
}  // namespace

SphereBoxDistance DistanceSphereBox(const ContactBox& box, const Eigen::Vector3d& centre_W, double radius) {
  return DistanceSphereBoxInBox(box, box.X_WB.inverse(Eigen::Isometry), centre_W, radius);
}

void BodyVelocities(const btMultiBody& body, std::vector<Eigen::Matrix<double, 6, 1>>* out) {
  const int n = body.getNumLinks();
  // Bullet gives each body's (omega, v) in its own COM frame; index 0 the base, i + 1 link i
  thread_local std::vector<btVector3> omega, vel;  // scratch: no allocation per step
  omega.resize(n + 1);
  vel.resize(n + 1);
  body.compTreeLinkVelocities(omega.data(), vel.data());
  out->resize(n + 1);
  for (int i = 0; i <= n; ++i) {
    const btTransform& T = i == 0 ? body.getBaseWorldTransform() : body.getLink(i - 1).m_cachedWorldTransform;
    const Eigen::Matrix3d R = ToEigenRotation(T);
    (*out)[i].head<3>() = R * ToEigen(omega[i]);
    (*out)[i].tail<3>() = R * ToEigen(vel[i]);
  }
}

std::vector<ContactShape> TetherLinkShapes(const std::vector<int>& links, double link_length,
                                           double radius, double friction,
                                           double stiffness_per_length, double damping_per_length,
                                           int points_per_link) {
  const int P = std::max(1, points_per_link);
  std::vector<ContactShape> shapes;
  for (int link : links) {
    ContactShape shape;
    shape.link = link;
    shape.kind = ContactShape::Kind::kSpheres;
    for (int j = 0; j < P; ++j)
      shape.centres_B.emplace_back(((j + 0.5) / P - 0.5) * link_length, 0, 0);
    shape.radius = radius;
    shape.stiffness = stiffness_per_length * link_length / P;
    shape.damping = damping_per_length * link_length / P;
    shape.friction = friction;
    shape.rolls = false;
    shape.axis_B = Eigen::Vector3d::UnitX();  // the link axis (tether_builder.h)
    shapes.push_back(shape);
  }
  return shapes;
}

int SoftContacts::CandidateCount(const ContactShape& shape) {
  return shape.kind == ContactShape::Kind::kSpheres ? static_cast<int>(shape.centres_B.size())
                                                    : 5 * static_cast<int>(shape.centres_B.size());
}

SoftContacts::SoftContacts(std::vector<ContactShape> shapes, std::vector<ContactBox> boxes, int passes)
    : shapes_(std::move(shapes)), boxes_(std::move(boxes)), max_passes_(passes) {
  if (passes < 1 || passes > kMaxPasses)
    throw std::invalid_argument("SoftContacts: expected 1 to " + std::to_string(kMaxPasses) + " friction passes, got " + std::to_string(passes));
  int keys = 0;
  for (const ContactShape& shape : shapes_) {
    key_offset_.push_back(keys);
    keys += CandidateCount(shape) * static_cast<int>(boxes_.size());
  }
  bristles_.assign(keys, Bristle{});
  for (const ContactShape& shape : shapes_) {
    double reach = 0;  // farthest point of any contact sphere from the COM
    for (const Eigen::Vector3d& c : shape.centres_B) reach = std::max(reach, c.norm() + shape.rim_radius);
    shape_reach_.push_back(reach + shape.radius);
  }
  for (const ContactBox& box : boxes_) {
    box_reach_.push_back(box.half_extents.norm());
    box_inverse_.push_back(box.X_WB.inverse(Eigen::Isometry));
  }
}

void SoftContacts::Candidates(const ContactShape& shape, const Eigen::Isometry3d& X_WB, int box_index,
                              std::vector<Eigen::Vector3d>* centres_W) const {
  const ContactBox& box = boxes_[box_index];
  const Eigen::Isometry3d& X_BW = box_inverse_[box_index];
  centres_W->clear();
  if (shape.kind == ContactShape::Kind::kSpheres) {
    for (const Eigen::Vector3d& c : shape.centres_B) centres_W->push_back(X_WB * c);
    return;
  }
  // rounded cylinder: per rim, the rim point deepest toward the box (against the box's normal at
  // the rim centre), and four fixed rim points used only when the axis is within 30 deg of that
  // normal (standing on an end face, where the deepest rim point is ill-defined); unused slots
  // are placed far away so that every candidate keeps its key.
  const Eigen::Vector3d axis_W = X_WB.linear() * shape.axis_B;
  Eigen::Vector3d e1 = axis_W.unitOrthogonal(), e2 = axis_W.cross(e1);
  for (const Eigen::Vector3d& c_B : shape.centres_B) {
    const Eigen::Vector3d c = X_WB * c_B;
    const Eigen::Vector3d n = DistanceSphereBoxInBox(box, X_BW, c, 0).normal_W;
    const Eigen::Vector3d n_perp = n - axis_W * axis_W.dot(n);
    const double s = n_perp.norm();
    const Eigen::Vector3d far = c + 1e6 * n;
    centres_W->push_back(s > 1e-9 ? Eigen::Vector3d(c - shape.rim_radius * n_perp / s) : far);
    const bool on_end = s < 0.5;  // sin(angle between axis and normal) < 0.5: within 30 deg
    for (int q = 0; q < 4; ++q) {
      const double a = 0.5 * M_PI * q;
      centres_W->push_back(on_end ? Eigen::Vector3d(c + shape.rim_radius * (std::cos(a) * e1 + std::sin(a) * e2)) : far);
    }
  }
}

void SoftContacts::Begin(const btMultiBody& body, double h,
                         const std::vector<Eigen::Matrix<double, 6, 1>>* free_acceleration) {
  h_ = h;
  passes_ = 0;
  forces_current_ = false;
  active_.clear();
  BodyVelocities(body, &velocities_);  // also for the whole step's solve (body_velocities)
  const int nb = static_cast<int>(boxes_.size());
  if (nb == 0) return;
  for (size_t si = 0; si < shapes_.size(); ++si) {
    const ContactShape& shape = shapes_[si];
    const int link = shape.link;
    const btTransform& T = link < 0 ? body.getBaseWorldTransform() : body.getLink(link).m_cachedWorldTransform;
    Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
    X_WB.linear() = ToEigenRotation(T);
    X_WB.translation() = ToEigen(T.getOrigin());
    const Eigen::Vector3d w_W = velocities_[link + 1].head<3>();
    const Eigen::Vector3d v_W = velocities_[link + 1].tail<3>();
    // the speeds that find speculative contacts: at the end of the unconstrained step
    Eigen::Vector3d w_free = w_W, v_free = v_W;
    if (free_acceleration) {
      w_free += h * (*free_acceleration)[link + 1].head<3>();
      v_free += h * (*free_acceleration)[link + 1].tail<3>();
    }
    const int count = CandidateCount(shape);
    // spheres fixed in the body are the same for every box; rim points depend on the box
    const bool per_box = shape.kind == ContactShape::Kind::kRoundedCylinder;
    if (!per_box) Candidates(shape, X_WB, 0, &centres_);
    // no point of the shape approaches anything faster than this within the step
    const double travel = h * (v_free.norm() + w_free.norm() * shape_reach_[si]);
    const double reach = shape_reach_[si] + travel;
    // a point farther from a box than it can travel is not a contact (with a margin over round-off:
    // the exact test below decides every pair it keeps)
    const double skip_beyond = 1e-9 + (1 + 1e-9) * travel;
    for (int b = 0; b < nb; ++b) {
      // cull: the body's bounding sphere (about its COM, grown by what it can travel this step)
      // misses the box's bounding sphere, or the box itself
      const Eigen::Vector3d com_B = box_inverse_[b] * X_WB.translation();
      if ((boxes_[b].X_WB.translation() - X_WB.translation()).norm() > reach + box_reach_[b] ||
          (com_B.cwiseAbs() - boxes_[b].half_extents).cwiseMax(0.0).norm() > reach) {
        for (int j = 0; j < count; ++j) bristles_[key_offset_[si] + j * nb + b].touching = false;
        continue;
      }
      if (per_box) Candidates(shape, X_WB, b, &centres_);
      for (int j = 0; j < count; ++j) {
        const int key = key_offset_[si] + j * nb + b;
        const SphereBoxDistance d =
            DistanceSphereBoxInBox(boxes_[b], box_inverse_[b], centres_[j], shape.radius, skip_beyond);
        if (d.distance > skip_beyond) {
          bristles_[key].touching = false;
          continue;
        }
        Bristle& bristle = bristles_[key];
        // touching, or (speculative) closing the gap within this step at the unconstrained speed
        const Eigen::Vector3d r = (shape.rolls ? d.surface_point_W : centres_[j]) - X_WB.translation();
        const Eigen::Vector3d v_p = v_W + w_W.cross(r);
        const Eigen::Vector3d v_p_free = free_acceleration ? Eigen::Vector3d(v_free + w_free.cross(r)) : v_p;
        if (!(d.distance < 0) && !(d.distance < -h * d.normal_W.dot(v_p_free))) {
          bristle.touching = false;
          continue;
        }
        Active a;
        a.speculative = d.distance >= 0;
        a.key = key;
        a.shape = static_cast<int>(si);
        a.link = link;
        a.box = b;
        a.n = d.normal_W;
        a.r = r;
        a.v_free = v_p;
        a.roll_axis = shape.rolls ? Eigen::Vector3d::Zero() : Eigen::Vector3d(X_WB.linear() * shape.axis_B);
        a.radius = shape.radius;
        a.w_free = w_W;
        // a speculative contact's spring starts at the touch (not at the gap): a spring stretched
        // across the gap would pull the point toward the surface, and a contact switched off
        // while the point crosses the gap within the step would let it sink unresisted (both
        // gained energy at landings with a stiff damper); touching up to h v early is the price
        a.delta = a.speculative ? 0.0 : -d.distance;
        a.k = shape.stiffness;
        a.c = shape.damping;
        a.mu = std::min(shape.friction, boxes_[b].friction);
        const bool fresh = !bristle.touching;
        if (fresh) {
          bristle.touching = true;
          bristle.s_W.setZero();
          bristle.sliding = false;
        }
        // start from the mode the contact ended the last step in (most steps then need one pass);
        // a new one from the mode its stick force at the unconstrained speed, k delta n - D v_p,
        // asks for (with one pass nothing would correct a stick outside the cone in its first step:
        // a point landing with a sideways speed on a frictionless floor would stop for a step)
        if (bristle.sliding) {
          a.mode = Mode::kSlide;
          a.slide_damping = bristle.slide_damping;
        } else if (fresh) {
          a.force = a.k * a.delta * a.n - (a.c + h * a.k) * v_p_free;
          a.v_end = v_p_free;
          Reclassify(a, &a.mode, &a.slide_damping, true);
        }
        a.s = bristle.s_W - a.n * a.n.dot(bristle.s_W);  // onto today's tangent plane
        active_.push_back(a);
      }
    }
  }
}

void SoftContacts::AddLoads(std::vector<BodyLoad>* loads) const {
  for (const Active& a : active_) {
    if (a.mode == Mode::kOff) continue;
    // Dm = t I + (D - t) n n^T (t: the tangential impedance; stick: t = D, isotropic). With
    // J = [A, I], A = -[r]x (v_p = v + omega x r):
    //   J^T Dm J = [A^T Dm A, A^T Dm; Dm A, Dm],  A^T Dm A = t (|r|^2 I - r r^T) + (D - t) m m^T,
    //   Dm A = -t [r]x + (D - t) n m^T,  m = A^T n = r x n,
    // rank-one updates instead of 3x3 products (this ran once per contact and pass).
    const double D = a.c + h_ * a.k;
    const double t = a.mode == Mode::kStick ? D : a.slide_damping;
    const double dn = D - t;
    const Eigen::Vector3d m = a.r.cross(a.n);
    Eigen::Vector3d f0 = a.k * a.delta * a.n - t * a.v_free - dn * a.n.dot(a.v_free) * a.n;
    if (a.mode == Mode::kStick) f0 -= a.k * a.s;
    Eigen::Matrix3d ArDA = (t * a.r.squaredNorm()) * Eigen::Matrix3d::Identity() - t * a.r * a.r.transpose();
    ArDA.noalias() += dn * m * m.transpose();
    Eigen::Matrix3d DA = -t * Skew(a.r);
    DA.noalias() += dn * a.n * m.transpose();
    BodyLoad& load = (*loads)[a.link + 1];
    load.active = true;
    load.inertia.topLeftCorner<3, 3>() += h_ * ArDA;
    load.inertia.topRightCorner<3, 3>() += h_ * DA.transpose();
    load.inertia.bottomLeftCorner<3, 3>() += h_ * DA;
    load.inertia.bottomRightCorner<3, 3>().diagonal().array() += h_ * t;
    load.inertia.bottomRightCorner<3, 3>().noalias() += (h_ * dn) * a.n * a.n.transpose();
    load.force.head<3>() += h_ * a.r.cross(f0);  // an impulse, as the springs' h tau
    load.force.tail<3>() += h_ * f0;
    if (!a.roll_axis.isZero()) {
      // a body that does not roll (its contact force acts on its axis) still has its roll about
      // that axis damped by the contact: the tangential impedance at the surface, D_t r^2
      const double c_roll = t * a.radius * a.radius;
      load.inertia.topLeftCorner<3, 3>().noalias() += (h_ * c_roll) * a.roll_axis * a.roll_axis.transpose();
      load.force.head<3>() -= (h_ * c_roll * a.roll_axis.dot(a.w_free)) * a.roll_axis;
    }
  }
}

Eigen::Matrix3d SoftContacts::Impedance(const Active& a) const {
  const double D = a.c + h_ * a.k;
  if (a.mode == Mode::kStick) return D * Eigen::Matrix3d::Identity();
  // sliding: the normal spring-damper, and a tangential damper of the friction's size
  const Eigen::Matrix3d nn = a.n * a.n.transpose();
  return D * nn + a.slide_damping * (Eigen::Matrix3d::Identity() - nn);
}

Eigen::Vector3d SoftContacts::EndForce(const Active& a, const ArticulatedSolver& solver,
                                       Eigen::Vector3d* v_end) const {
  const Eigen::Matrix<double, 6, 1>& dv = solver.BodyDelta(a.link);  // (omega, v) of the COM
  *v_end = a.v_free + dv.tail<3>() + dv.head<3>().cross(a.r);
  Eigen::Vector3d f = a.k * a.delta * a.n - Impedance(a) * *v_end;
  if (a.mode == Mode::kStick) f -= a.k * a.s;
  return f;
}

bool SoftContacts::Update(const ArticulatedSolver& solver) {
  // after the last allowed pass the modes stay those of the solve, so that Commit's bristles and
  // forces belong to the velocities the step keeps
  forces_current_ = false;
  if (++passes_ >= max_passes_) return false;
  bool changed = false;
  for (Active& a : active_) {
    if (a.mode == Mode::kOff) continue;
    Eigen::Vector3d& v_end = a.v_end;
    a.force = EndForce(a, solver, &v_end);
    if (a.speculative && !(a.force.dot(a.n) > 0)) {
      // a speculative contact that does not push by the end of the step never touched
      a.mode = Mode::kOff;
      a.force.setZero();
      changed = true;
      continue;
    }
    changed = Reclassify(a, &a.mode, &a.slide_damping) || changed;
  }
  // no change: every force and end velocity is that of the solve the step keeps (Commit's)
  forces_current_ = !changed;
  return changed;
}

bool SoftContacts::Reclassify(const Active& a, Mode* mode, double* damper, bool exact) const {
  Mode m = *mode;
  double sd = *damper;
  const Eigen::Vector3d& v_end = a.v_end;
  bool changed = false;
  // no release within the step: a contact found at its start stays a linear spring-damper to its
  // end (passive; it may pull by at most k times the separation reached within the step). A
  // contact that pulls carries no friction.
  const double fn = std::max(0.0, a.force.dot(a.n));
  const Eigen::Vector3d ft = a.force - a.n * a.n.dot(a.force);
  const double D = a.c + h_ * a.k;
  // mode changes whose effect on the force is below kForceTolerance do not ask for another
  // pass (a point resting at zero depth has f_n ~ 1e-16 N and slides at round-off speeds; its
  // slide damper mu f_n / |v_t| is a ratio of noise that changed on every pass)
  if (m == Mode::kStick) {
    if (ft.norm() > a.mu * fn + kForceTolerance) {
      // outside the cone: slide, starting from the stick impedance scaled down to the cone
      m = Mode::kSlide;
      sd = D * a.mu * fn / ft.norm();
      changed = true;
    }
  } else {
    // sliding: the tangential damper that gives mu f_n at this pass's slip speed; as large as
    // the stick impedance (the point barely moves): it sticks after all
    const Eigen::Vector3d vt = v_end - a.n * a.n.dot(v_end);
    const double vt_norm = vt.norm();
    const double wanted = vt_norm > 0 ? a.mu * fn / vt_norm : (fn > 0 ? D : 0);
    if (wanted >= D) {
      m = Mode::kStick;
      changed = true;
    } else if (std::abs(wanted - sd) > 0.05 * sd &&
               std::abs(wanted - sd) * vt_norm > kForceTolerance) {
      sd = wanted;
      changed = true;
    } else if (exact) {
      sd = wanted;  // within the dead band: no re-solve, but the next step's is exact
    }
  }
  *mode = m;
  *damper = sd;
  return changed;
}

void SoftContacts::Commit(const ArticulatedSolver& solver) {
  for (Active& a : active_) {
    Bristle& bristle = bristles_[a.key];
    if (a.mode == Mode::kOff) {
      bristle.touching = false;
      a.force.setZero();
      a.delta_end = 0;
      a.s_end.setZero();
      continue;
    }
    if (!forces_current_) a.force = EndForce(a, solver, &a.v_end);
    if (a.speculative && !(a.force.dot(a.n) > 0)) {
      // a speculative contact that does not push by the end of the step never touched (with the
      // passes run out, or one pass, the solve kept its spring-damper: it damped the point's
      // approach, or pulled on a point leaving): reported as no contact, no bristle kept
      a.mode = Mode::kOff;
      bristle.touching = false;
      a.force.setZero();
      a.delta_end = 0;
      a.s_end.setZero();
      continue;
    }
    const Eigen::Vector3d& v_end = a.v_end;
    const Eigen::Vector3d vt = v_end - a.n * a.n.dot(v_end);
    // stick: the bristle stretches with the point's tangential material velocity; slide: it is
    // left at the friction force of this step, f_t = -k s (so a contact that sticks next keeps it).
    const Eigen::Vector3d ft = a.force - a.n * a.n.dot(a.force);
    bristle.s_W = a.mode == Mode::kStick ? Eigen::Vector3d(a.s + h_ * vt) : Eigen::Vector3d(-ft / a.k);
    // the bristle never stores more than the cone allows: a contact kept sticking outside it (the
    // passes ran out) would otherwise carry its excess into every later step (with 2 passes that
    // held the sine's tether back: 6.4 mm mean lateral error instead of 2.6)
    const double limit = a.mu * std::max(0.0, a.force.dot(a.n)) / a.k;
    const double stretch = bristle.s_W.norm();
    if (stretch > limit) bristle.s_W *= limit / stretch;
    // the next step starts in the mode this step's end asks for (with one pass: lagged friction)
    Mode next_mode = a.mode;
    double next_damping = a.slide_damping;
    Reclassify(a, &next_mode, &next_damping, true);
    a.delta_end = a.delta - h_ * a.n.dot(v_end);
    a.s_end = bristle.s_W;
    bristle.sliding = next_mode == Mode::kSlide;
    bristle.slide_damping = next_damping;
  }
}

int SoftContacts::ActiveContacts() const {
  int count = 0;
  for (const Active& a : active_) count += a.mode != Mode::kOff;
  return count;
}

Eigen::Vector3d SoftContacts::ForceOnBox(int box, int shape) const {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (const Active& a : active_)
    if (a.box == box && (shape < 0 || a.shape == shape)) f -= a.force;
  return f;
}

double SoftContacts::MaxPenetration(int box, int shape) const {
  double depth = 0;
  for (const Active& a : active_)
    if (a.box == box && (shape < 0 || a.shape == shape) && a.mode != Mode::kOff) depth = std::max(depth, a.delta);
  return depth;
}

double SoftContacts::ElasticEnergy() const {
  double energy = 0;
  for (const Active& a : active_)
    energy += 0.5 * a.k * (a.delta_end * a.delta_end + a.s_end.squaredNorm());
  return energy;
}

}  // namespace capsim::tether
