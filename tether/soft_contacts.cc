// Soft tether contacts solved in the backward-Euler articulated pass (model in soft_contacts.h).
#include "tether/soft_contacts.h"
#include "common/skew.h"
#include "tether/bullet_convert.h"
#include "tether/collision_groups.h"
#include "tether/sphere_query.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <bullet/BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionWorld.h>
#include <bullet/BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <bullet/BulletCollision/CollisionShapes/btBoxShape.h>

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

SphereBoxDistance DistanceSphereCylinder(const ContactCylinder& cylinder, const Eigen::Vector3d& centre_W,
                                         double radius) {
  const Eigen::Vector3d p = cylinder.X_WB.inverse(Eigen::Isometry) * centre_W;
  const double a = cylinder.radius - cylinder.rounding, b = cylinder.half_length - cylinder.rounding;
  const double rho = std::hypot(p.x(), p.y());
  const Eigen::Vector3d radial = rho > 0 ? Eigen::Vector3d(p.x() / rho, p.y() / rho, 0) : Eigen::Vector3d::UnitX();
  SphereBoxDistance out;
  Eigen::Vector3d n_B, surface_B;
  if (rho > a || std::abs(p.z()) > b) {
    // outside the core: its nearest point, then out by the rounding
    const Eigen::Vector3d q = std::min(rho, a) * radial + Eigen::Vector3d(0, 0, std::clamp(p.z(), -b, b));
    const double d = (p - q).norm();
    n_B = (p - q) / d;
    out.distance = d - cylinder.rounding - radius;
    surface_B = q + cylinder.rounding * n_B;
  } else {
    // inside the core: through the nearer of the side and the end face
    const double side = a - rho, end = b - std::abs(p.z());
    n_B = side < end ? radial : Eigen::Vector3d(0, 0, p.z() >= 0 ? 1.0 : -1.0);
    const double depth = std::min(side, end) + cylinder.rounding;
    out.distance = -depth - radius;
    surface_B = p + depth * n_B;
  }
  out.normal_W = cylinder.X_WB.linear() * n_B;
  out.surface_point_W = cylinder.X_WB * surface_B;
  return out;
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

int SoftContacts::CandidateCount(int si) const {
  const ContactShape& shape = shapes_[si];
  if (shape.kind == ContactShape::Kind::kSpheres) return static_cast<int>(shape.centres_B.size());
  // per circle: five rim points and the circle's centre (an end face's middle)
  return 6 * static_cast<int>(std::max(shape.centres_B.size(), circles_B_[si].size()));
}

// The queries' own dispatcher (Bullet's algorithms are chosen per pair of shape types; a small
// pool: a query holds one algorithm and one manifold at a time).
struct SoftContacts::Narrowphase {
  static btDefaultCollisionConstructionInfo Pools() {
    btDefaultCollisionConstructionInfo info;
    info.m_defaultMaxPersistentManifoldPoolSize = 16;
    info.m_defaultMaxCollisionAlgorithmPoolSize = 16;
    return info;
  }
  btDefaultCollisionConfiguration config{Pools()};
  btCollisionDispatcher dispatcher{&config};
  btDispatcherInfo info;
};

ContactObstacle BoxObstacle(const ContactBox& box) {
  struct Owned {
    btBoxShape shape;
    btCollisionObject object;
    explicit Owned(const ContactBox& b) : shape(ToBullet(Eigen::Vector3d(b.half_extents))) {
      shape.setMargin(0);
      object.setCollisionShape(&shape);
      object.setWorldTransform(ToBullet(b.X_WB));
    }
  };
  auto owned = std::make_shared<Owned>(box);
  ContactObstacle o;
  o.object = std::shared_ptr<const btCollisionObject>(owned, &owned->object);
  o.friction = box.friction;
  o.box = box;
  return o;
}

SoftContacts::SoftContacts(std::vector<ContactShape> shapes, std::vector<ContactObstacle> obstacles, int passes)
    : shapes_(std::move(shapes)), obstacles_(std::move(obstacles)), max_passes_(passes) {
  if (passes < 1 || passes > kMaxPasses)
    throw std::invalid_argument("SoftContacts: expected 1 to " + std::to_string(kMaxPasses) + " friction passes, got " + std::to_string(passes));
  for (const ContactShape& shape : shapes_) {
    circles_B_.emplace_back();
    if (shape.kind != ContactShape::Kind::kRoundedCylinder || shape.centres_B.size() != 2) {
      circles_B_.back() = shape.centres_B;
      continue;
    }
    const Eigen::Vector3d a = shape.centres_B[0], b = shape.centres_B[1];
    const int n = std::max(2, static_cast<int>(std::ceil((b - a).norm() / (4 * shape.radius) - 1e-9)) + 1);
    for (int i = 0; i < n; ++i) circles_B_.back().push_back(a + (b - a) * (static_cast<double>(i) / (n - 1)));
  }
  int keys = 0;
  for (std::size_t si = 0; si < shapes_.size(); ++si) {
    key_offset_.push_back(keys);
    keys += CandidateCount(static_cast<int>(si)) * static_cast<int>(obstacles_.size()) * kPointsPerPair;
  }
  bristles_.assign(keys, Bristle{});
  for (const ContactShape& shape : shapes_) {
    double reach = 0;  // farthest point of any contact sphere from the COM
    for (const Eigen::Vector3d& c : shape.centres_B) reach = std::max(reach, c.norm() + shape.rim_radius);
    shape_reach_.push_back(reach + shape.radius);
  }
  for (std::size_t b = 0; b < obstacles_.size(); ++b) {
    const ContactObstacle& o = obstacles_[b];
    if (!o.object || !o.object->getCollisionShape())
      throw std::invalid_argument("SoftContacts: obstacle " + std::to_string(b) + " has no collision object");
    obstacle_index_[o.object.get()] = static_cast<int>(b);
    btVector3 lo, hi;
    o.object->getCollisionShape()->getAabb(o.object->getWorldTransform(), lo, hi);
    bounds_W_.emplace_back(ToEigen(lo), ToEigen(hi));
    if (o.box) {
      box_reach_.push_back(o.box->half_extents.norm());
      box_inverse_.push_back(o.box->X_WB.inverse(Eigen::Isometry));
    } else if (o.cylinder) {
      box_reach_.push_back(std::numeric_limits<double>::infinity());
      box_inverse_.push_back(Eigen::Isometry3d::Identity());
    } else {
      box_reach_.push_back(std::numeric_limits<double>::infinity());
      box_inverse_.push_back(Eigen::Isometry3d::Identity());
      if (!narrowphase_) narrowphase_ = std::make_unique<Narrowphase>();
    }
  }
}

SoftContacts::~SoftContacts() = default;

void SoftContacts::SetCollisionWorld(btCollisionWorld* world, const btMultiBody& body) {
  if (world_) throw std::logic_error("SoftContacts::SetCollisionWorld: already in a world");
  world_ = world;
  body_ = &body;
  if (chain_) chain_->AddToWorld(world, kGroupStatic | kGroupArm, body);
}

void SoftContacts::SetSelfPairFriction(double tether_tether, double tether_capsule) {
  self_pair_friction_[0][0] = tether_tether;
  self_pair_friction_[0][1] = self_pair_friction_[1][0] = tether_capsule;
}

void SoftContacts::SetChainBodies(std::vector<ChainBody> bodies, bool self_contacts) {
  if (bodies.size() != shapes_.size()) throw std::invalid_argument("SoftContacts: one chain body per shape expected");
  for (std::size_t i = 0; i < bodies.size(); ++i)
    if (bodies[i].link != shapes_[i].link) throw std::invalid_argument("SoftContacts: chain body " + std::to_string(i) + " is not its shape's link");
  chain_ = std::make_unique<ChainColliders>(std::move(bodies), self_contacts);
  if (world_) chain_->AddToWorld(world_, kGroupStatic | kGroupArm, *body_);
}

int SoftContacts::Key(int shape_index, int candidate, int obstacle, int rank) const {
  const int nb = static_cast<int>(obstacles_.size());
  return key_offset_[shape_index] + (candidate * nb + obstacle) * kPointsPerPair + rank;
}

void SoftContacts::NearObstacles(int si, const Eigen::Vector3d& centre_W, double radius, std::vector<int>* out) const {
  out->clear();
  const Eigen::AlignedBox3d query(centre_W.array() - radius, centre_W.array() + radius);
  if (chain_ && chain_->in_world()) {
    // Bullet's broadphase: the static bodies it paired with this shape's body; those of our obstacles
    for (const btCollisionObject* o : chain_->near_statics(si)) {
      const auto it = obstacle_index_.find(o);
      if (it != obstacle_index_.end()) out->push_back(it->second);
    }
    std::sort(out->begin(), out->end());
    // obstacles not in that world (none, when the world built them): by their bounds
    for (std::size_t b = 0; b < obstacles_.size(); ++b) {
      if (!obstacles_[b].object->getBroadphaseHandle() && bounds_W_[b].intersects(query))
        out->insert(std::lower_bound(out->begin(), out->end(), static_cast<int>(b)), static_cast<int>(b));
    }
    return;
  }
  for (std::size_t b = 0; b < obstacles_.size(); ++b)
    if (bounds_W_[b].intersects(query)) out->push_back(static_cast<int>(b));
}

void SoftContacts::Candidates(const ContactShape& shape, const Eigen::Isometry3d& X_WB, int box_index,
                              std::vector<Eigen::Vector3d>* centres_W) const {
  centres_W->clear();
  if (shape.kind == ContactShape::Kind::kSpheres) {
    for (const Eigen::Vector3d& c : shape.centres_B) centres_W->push_back(X_WB * c);
    return;
  }
  const Eigen::Vector3d axis_W = X_WB.linear() * shape.axis_B;
  for (const Eigen::Vector3d& c_B : shape.centres_B) {
    const Eigen::Vector3d c = X_WB * c_B;
    RimPoints(shape, axis_W, c, BoxDistance(box_index, c, 0).normal_W, centres_W);
  }
}

SphereBoxDistance SoftContacts::BoxDistance(int b, const Eigen::Vector3d& centre_W, double radius,
                                            double skip_beyond) const {
  return DistanceSphereBoxInBox(*obstacles_[b].box, box_inverse_[b], centre_W, radius, skip_beyond);
}

void SoftContacts::RimPoints(const ContactShape& shape, const Eigen::Vector3d& axis_W,
                             const Eigen::Vector3d& c, const Eigen::Vector3d& n,
                             std::vector<Eigen::Vector3d>* points_W) {
  // rounded cylinder: per rim, the rim point deepest toward the obstacle (against its normal n at
  // the rim centre), and four fixed rim points used only when the axis is within 30 deg of that
  // normal (standing on an end face, where the deepest rim point is ill-defined); unused slots
  // are placed far away so that every candidate keeps its key.
  const Eigen::Vector3d e1 = axis_W.unitOrthogonal(), e2 = axis_W.cross(e1);
  const Eigen::Vector3d n_perp = n - axis_W * axis_W.dot(n);
  const double s = n_perp.norm();
  const Eigen::Vector3d far = c + 1e6 * n;
  points_W->push_back(s > 1e-9 ? Eigen::Vector3d(c - shape.rim_radius * n_perp / s) : far);
  const bool on_end = s < 0.5;  // sin(angle between axis and normal) < 0.5: within 30 deg
  for (int q = 0; q < 4; ++q) {
    const double a = 0.5 * M_PI * q;
    points_W->push_back(on_end ? Eigen::Vector3d(c + shape.rim_radius * (std::cos(a) * e1 + std::sin(a) * e2)) : far);
  }
}

void SoftContacts::QueryObstacle(int si, const Eigen::Isometry3d& X_WB, int b, double skip_beyond,
                                 std::vector<Candidate>* out) {
  out->clear();
  const ContactShape& shape = shapes_[si];
  const btCollisionObject& object = *obstacles_[b].object;
  thread_local std::vector<SphereContact> hits, rims;
  const ContactObstacle& obstacle = obstacles_[b];
  auto query = [&](const Eigen::Vector3d& centre, double radius, std::vector<SphereContact>* found) {
    found->clear();
    if (obstacle.cylinder) {  // the closed form (ContactObstacle says why)
      const SphereBoxDistance d = DistanceSphereCylinder(*obstacle.cylinder, centre, radius);
      if (d.distance <= skip_beyond) found->push_back({d.distance, d.normal_W, d.surface_point_W, -1});
      return;
    }
    QuerySphere(&narrowphase_->dispatcher, narrowphase_->info, object, centre, radius, skip_beyond,
                kPointsPerPair, found, obstacle.triangle_normals_W.empty() ? nullptr : &obstacle.triangle_normals_W);
  };
  double scale = 1;
  auto add = [&](int candidate, int rank, const Eigen::Vector3d& centre, const SphereContact& hit) {
    Candidate c;
    c.scale = scale;
    c.key = Key(si, candidate, b, rank);
    c.centre_W = centre;
    c.distance = hit.distance;
    c.normal_W = hit.normal_W;
    c.surface_point_W = hit.point_W;
    out->push_back(c);
  };
  if (shape.kind == ContactShape::Kind::kSpheres) {
    for (std::size_t j = 0; j < shape.centres_B.size(); ++j) {
      const Eigen::Vector3d centre = X_WB * shape.centres_B[j];
      query(centre, shape.radius, &hits);
      for (std::size_t k = 0; k < hits.size(); ++k) add(static_cast<int>(j), static_cast<int>(k), centre, hits[k]);
    }
    return;
  }
  // rounded cylinder: the obstacle's normals near each circle (its bounding sphere), and per
  // normal the circle's points toward it; of each point's contacts the one along that normal;
  // an end circle's centre covers the middle of its end face
  const Eigen::Vector3d axis_W = X_WB.linear() * shape.axis_B;
  const std::vector<Eigen::Vector3d>& circles = circles_B_[si];
  scale = static_cast<double>(shape.centres_B.size()) / static_cast<double>(circles.size());
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < circles.size(); ++i) {
    const Eigen::Vector3d c = X_WB * circles[i];
    const bool end = i == 0 || i + 1 == circles.size();
    query(c, shape.rim_radius + shape.radius, &rims);
    const std::vector<SphereContact> normals = rims;
    for (std::size_t k = 0; k < normals.size(); ++k) {
      points.clear();
      RimPoints(shape, axis_W, c, normals[k].normal_W, &points);
      if (end) points.push_back(c);
      for (std::size_t q = 0; q < points.size(); ++q) {
        if ((points[q] - c).norm() > 2 * shape.rim_radius + 1) continue;  // an unused slot
        query(points[q], shape.radius, &hits);
        const SphereContact* best = nullptr;
        for (const SphereContact& h : hits)
          if (h.normal_W.dot(normals[k].normal_W) > 0.70710678118654752 &&
              (!best || h.normal_W.dot(normals[k].normal_W) > best->normal_W.dot(normals[k].normal_W)))
            best = &h;
        if (best) add(static_cast<int>(6 * i + q), static_cast<int>(k), points[q], *best);
      }
    }
  }  std::sort(out->begin(), out->end(), [](const Candidate& x, const Candidate& y) { return x.key < y.key; });
}

void SoftContacts::Begin(const btMultiBody& body, double h,
                         const std::vector<Eigen::Matrix<double, 6, 1>>* free_acceleration) {
  h_ = h;
  passes_ = 0;
  forces_current_ = false;
  active_.clear();
  BodyVelocities(body, &velocities_);  // also for the whole step's solve (body_velocities)
  const int nb = static_cast<int>(obstacles_.size());
  // no point of a shape approaches anything faster than its travel within the step: h times its
  // speed at the end of the unconstrained step (the speeds that find speculative contacts)
  travel_.resize(shapes_.size());
  double max_travel = 0;
  for (size_t si = 0; si < shapes_.size(); ++si) {
    const int link = shapes_[si].link;
    Eigen::Vector3d w_free = velocities_[link + 1].head<3>(), v_free = velocities_[link + 1].tail<3>();
    if (free_acceleration) {
      w_free += h * (*free_acceleration)[link + 1].head<3>();
      v_free += h * (*free_acceleration)[link + 1].tail<3>();
    }
    travel_[si] = h * (v_free.norm() + w_free.norm() * shape_reach_[si]);
    max_travel = std::max(max_travel, travel_[si]);
  }
  // a pair closes at most both bodies' travel within the step; each body's bounds grow by its
  // share of that, and 0.1 mm (the static bodies' are Bullet's, grown by its 2 cm)
  const double max_gap = 1e-9 + 2 * (1 + 1e-9) * max_travel;
  if (chain_ && chain_->in_world()) chain_->Update(body, 0.5 * max_gap + 1e-4, max_gap);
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
    const int count = CandidateCount(static_cast<int>(si));
    // spheres fixed in the body are the same for every box; rim points depend on the box
    const bool per_box = shape.kind == ContactShape::Kind::kRoundedCylinder;
    if (!per_box) Candidates(shape, X_WB, 0, &centres_);
    const double travel = travel_[si];
    const double reach = shape_reach_[si] + travel;
    // a point farther from an obstacle than it can travel is not a contact (with a margin over
    // round-off: the exact test below decides every pair it keeps)
    const double skip_beyond = 1e-9 + (1 + 1e-9) * travel;
    NearObstacles(static_cast<int>(si), X_WB.translation(), reach * (1 + 1e-9) + 1e-9, &near_);
    auto forget = [&](int b) {  // no contact of this shape with obstacle b in this step
      for (int j = 0; j < count; ++j)
        for (int r = 0; r < kPointsPerPair; ++r) bristles_[Key(static_cast<int>(si), j, b, r)].touching = false;
    };
    std::size_t next_near = 0;
    for (int b = 0; b < nb; ++b) {
      const bool near = next_near < near_.size() && near_[next_near] == b;
      if (near) ++next_near;
      const ContactObstacle& obstacle = obstacles_[b];
      if (!near) {
        forget(b);
        continue;
      }
      candidates_.clear();
      if (obstacle.box) {
        // cull: the body's bounding sphere (about its COM, grown by what it can travel this step)
        // misses the box's bounding sphere, or the box itself
        const ContactBox& box = *obstacle.box;
        const Eigen::Vector3d com_B = box_inverse_[b] * X_WB.translation();
        if ((box.X_WB.translation() - X_WB.translation()).norm() > reach + box_reach_[b] ||
            (com_B.cwiseAbs() - box.half_extents).cwiseMax(0.0).norm() > reach) {
          forget(b);
          continue;
        }
        if (per_box) Candidates(shape, X_WB, b, &centres_);
        const int points = static_cast<int>(centres_.size());
        for (int j = 0; j < points; ++j) {
          const SphereBoxDistance d = BoxDistance(b, centres_[j], shape.radius, skip_beyond);
          if (d.distance > skip_beyond) {
            bristles_[Key(static_cast<int>(si), j, b, 0)].touching = false;
            continue;
          }
          candidates_.push_back({1.0, Key(static_cast<int>(si), j, b, 0), centres_[j], d.distance, d.normal_W, d.surface_point_W});
        }
      } else {
        // Bullet's narrowphase (or a cylinder's closed form); the keys not returned are not touching
        QueryObstacle(static_cast<int>(si), X_WB, b, skip_beyond, &candidates_);
        std::size_t next = 0;
        for (int j = 0; j < count; ++j)
          for (int r = 0; r < kPointsPerPair; ++r) {
            const int key = Key(static_cast<int>(si), j, b, r);
            if (next < candidates_.size() && candidates_[next].key == key) ++next;
            else bristles_[key].touching = false;
          }
      }
      for (const Candidate& d : candidates_) {
        const int key = d.key;
        Bristle& bristle = bristles_[key];
        // touching, or (speculative) closing the gap within this step at the unconstrained speed
        const Eigen::Vector3d r = (shape.rolls ? d.surface_point_W : d.centre_W) - X_WB.translation();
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
        a.k = d.scale * shape.stiffness;
        a.c = d.scale * shape.damping;
        const double pair = obstacle.pair_friction[static_cast<std::size_t>(shape.body)];
        a.mu = std::isnan(pair) ? std::min(shape.friction, obstacle.friction) : pair;
        Activate(&a, &bristle, v_p_free);
      }
    }
  }
  if (self_contacts()) AddSelfContacts(body, h, free_acceleration);
}

void SoftContacts::Activate(Active* contact, Bristle* bristle, const Eigen::Vector3d& v_p_free) {
  Active& a = *contact;
  const bool fresh = !bristle->touching;
  if (fresh) {
    bristle->touching = true;
    bristle->s_W.setZero();
    bristle->sliding = false;
  }
  // start from the mode the contact ended the last step in (most steps then need one pass);
  // a new one from the mode its stick force at the unconstrained speed, k delta n - D v_p,
  // asks for (with one pass nothing would correct a stick outside the cone in its first step:
  // a point landing with a sideways speed on a frictionless floor would stop for a step)
  if (bristle->sliding) {
    a.mode = Mode::kSlide;
    a.slide_damping = bristle->slide_damping;
  } else if (fresh) {
    a.force = a.k * a.delta * a.n - (a.c + h_ * a.k) * v_p_free;
    a.v_end = v_p_free;
    Reclassify(a, &a.mode, &a.slide_damping, true);
  }
  a.s = bristle->s_W - a.n * a.n.dot(bristle->s_W);  // onto today's tangent plane
  active_.push_back(a);
}

void SoftContacts::AddSelfContacts(const btMultiBody& body, double h,
                                   const std::vector<Eigen::Matrix<double, 6, 1>>* free_acceleration) {
  std::vector<int> touching;
  for (const SelfContactPoint& p : chain_->self_contacts()) {
    const int sa = p.a, sb = p.b;  // body i is shape i
    const ContactShape& A = shapes_[sa];
    const ContactShape& B = shapes_[sb];
    auto pose = [&](int link) -> btTransform {
      return link < 0 ? body.getBaseWorldTransform() : body.getLink(link).m_cachedWorldTransform;
    };
    const Eigen::Vector3d com_a = ToEigen(pose(A.link).getOrigin()), com_b = ToEigen(pose(B.link).getOrigin());
    // a body that does not roll takes the force on its axis (as against obstacles)
    const Eigen::Vector3d r = (A.rolls ? p.point_a_W : Eigen::Vector3d(p.point_a_W + A.radius * p.normal_W)) - com_a;
    const Eigen::Vector3d r_b = p.point_b_W - com_b;
    auto point_velocity = [&](int link, const Eigen::Vector3d& rr, bool at_end) {
      Eigen::Vector3d w = velocities_[link + 1].head<3>(), v = velocities_[link + 1].tail<3>();
      if (at_end && free_acceleration) {
        w += h * (*free_acceleration)[link + 1].head<3>();
        v += h * (*free_acceleration)[link + 1].tail<3>();
      }
      return Eigen::Vector3d(v + w.cross(rr));
    };
    // relative to the other body, which keeps its free velocity through the step
    const Eigen::Vector3d v_p = point_velocity(A.link, r, false) - point_velocity(B.link, r_b, true);
    const Eigen::Vector3d v_p_free = point_velocity(A.link, r, true) - point_velocity(B.link, r_b, true);
    const std::uint64_t pair_key = (static_cast<std::uint64_t>(p.a) << 32) | static_cast<std::uint32_t>(p.b);
    auto [it, added] = pair_bristle_.emplace(pair_key, static_cast<int>(bristles_.size()));
    if (added) bristles_.push_back(Bristle{});
    Bristle& bristle = bristles_[it->second];
    if (!(p.distance < 0) && !(p.distance < -h * p.normal_W.dot(v_p_free))) {
      bristle.touching = false;
      continue;
    }
    touching.push_back(it->second);
    Active a;
    a.speculative = p.distance >= 0;
    a.key = it->second;
    a.shape = sa;
    a.link = A.link;
    a.box = -1;
    a.other_link = B.link;
    a.r_other = r_b;
    a.n = p.normal_W;
    a.r = r;
    a.v_free = v_p;
    a.roll_axis = A.rolls ? Eigen::Vector3d::Zero() : Eigen::Vector3d(ToEigenRotation(pose(A.link)) * A.axis_B);
    a.radius = A.radius;
    a.w_free = velocities_[A.link + 1].head<3>() - velocities_[B.link + 1].head<3>();
    a.delta = a.speculative ? 0.0 : -p.distance;
    a.k = A.stiffness;
    a.c = A.damping;
    const double pair = self_pair_friction_[A.body][B.body];
    a.mu = std::isnan(pair) ? std::min(A.friction, B.friction) : pair;
    Activate(&a, &bristle, v_p_free);
  }
  // pairs touching at the last step and not now start afresh when they meet again
  for (int key : pair_keys_touching_)
    if (std::find(touching.begin(), touching.end(), key) == touching.end()) bristles_[key].touching = false;
  pair_keys_touching_ = std::move(touching);
}

void SoftContacts::AddLoads(std::vector<BodyLoad>* loads) const {
  // the reactions of the last step's pair contacts on their later bodies: external impulses
  for (const Reaction& reaction : reactions_) {
    BodyLoad& load = (*loads)[reaction.link + 1];
    load.active = true;
    load.force.head<3>() += h_ * reaction.r.cross(reaction.force);
    load.force.tail<3>() += h_ * reaction.force;
  }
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
  reactions_.clear();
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
    if (a.box < 0) reactions_.push_back({a.other_link, a.r_other, Eigen::Vector3d(-a.force)});
  }
}

int SoftContacts::ActiveContacts() const {
  int count = 0;
  for (const Active& a : active_) count += a.mode != Mode::kOff;
  return count;
}

Eigen::Vector3d SoftContacts::ForceOnObstacle(int box, int shape) const {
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
