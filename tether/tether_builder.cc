// Tether + capsule multibody. Layout, joint placement and stiffness in tether_builder.h and
// tether_params.h.
#include "tether/tether_builder.h"

#include <cmath>

#include <bullet/BulletCollision/CollisionShapes/btCapsuleShape.h>
#include <bullet/BulletCollision/CollisionShapes/btCylinderShape.h>

#include "tether/bullet_convert.h"

namespace capsim::tether {
namespace {

// R_KC: capsule frame in the last tether link frame at rest (Cz = Kx, Cy = Ky).
Eigen::Matrix3d RestRotationLinkToCapsule() {
  return Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

}  // namespace

Eigen::Vector3d SolidCapsuleInertia(double r, double length, double mass) {
  // cylinder of height h plus a sphere split in two hemispheres at its ends, uniform density.
  const double h = std::max(length - 2 * r, 0.0);
  const double v_cyl = M_PI * r * r * h, v_sph = 4.0 / 3.0 * M_PI * r * r * r;
  const double mc = mass * v_cyl / (v_cyl + v_sph), ms = mass - mc;
  const double axial = mc * r * r / 2 + ms * 2 * r * r / 5;
  const double transverse =
      mc * (r * r / 4 + h * h / 12) + ms * (2 * r * r / 5 + h * h / 4 + 3 * h * r / 8);
  return Eigen::Vector3d(transverse, transverse, axial);
}

Eigen::Vector3d SolidCylinderInertia(double r, double length, double mass) {
  const double axial = mass * r * r / 2;
  const double transverse = mass * (3 * r * r + length * length) / 12;
  return Eigen::Vector3d(transverse, transverse, axial);
}

TetherBody::~TetherBody() {
  if (world_) {
    if (springs_ && springs_->mode() == SpringMode::kImplicitRows)
      world_->removeMultiBodyConstraint(springs_.get());
    if (auto* tw = dynamic_cast<TetherDynamicsWorld*>(world_)) tw->RemoveSprings(springs_.get());
    for (auto& c : colliders_) world_->removeCollisionObject(c.get());
    world_->removeMultiBody(body_.get());
  }
}

const btCollisionObject* TetherBody::capsule_collider() const {
  return capsule_link_ >= 0 ? body_->getLink(capsule_link_).m_collider : nullptr;  // null if soft
}

Eigen::Vector3d TetherBody::LinkPosition(int link) const {
  return ToEigen(link < 0 ? body_->getBasePos() : body_->getLink(link).m_cachedWorldTransform.getOrigin());
}

Eigen::Isometry3d TetherBody::LinkPose(int link) const {
  const btTransform T = link < 0 ? body_->getBaseWorldTransform()
                                 : body_->getLink(link).m_cachedWorldTransform;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const btQuaternion q = T.getRotation();
  X.linear() = ToEigen(q).toRotationMatrix();
  X.translation() = ToEigen(T.getOrigin());
  return X;
}

void TetherBody::RefreshKinematics() {
  if (tether_world_)
    tether_world_->ForwardKinematics(body_.get());  // which the next step then need not redo
  else
    body_->forwardKinematics(scratch_q_, scratch_m_);
}

double TetherBody::KineticEnergy() const {
  const int n = body_->getNumLinks();
  // compTreeLinkVelocities: index 0 the base, i + 1 link i, each in its own (COM) frame.
  std::vector<btVector3> omega(n + 1), vel(n + 1);
  body_->compTreeLinkVelocities(omega.data(), vel.data());
  auto body_energy = [](double mass, const btVector3& I, const btVector3& w, const btVector3& v) {
    return 0.5 * mass * v.length2() +
           0.5 * (I.x() * w.x() * w.x() + I.y() * w.y() * w.y() + I.z() * w.z() * w.z());
  };
  double energy = 0;
  if (!body_->hasFixedBase())
    energy += body_energy(body_->getBaseMass(), body_->getBaseInertia(), omega[0], vel[0]);
  for (int i = 0; i < n; ++i) {
    energy += body_energy(body_->getLinkMass(i), body_->getLinkInertia(i), omega[i + 1], vel[i + 1]);
  }
  return energy;
}

double TetherBody::GravityEnergy(const Eigen::Vector3d& g) const {
  double energy = 0;
  if (!body_->hasFixedBase()) energy -= body_->getBaseMass() * g.dot(ToEigen(body_->getBasePos()));
  for (int i = 0; i < body_->getNumLinks(); ++i) {
    energy -= body_->getLinkMass(i) *
              g.dot(ToEigen(body_->getLink(i).m_cachedWorldTransform.getOrigin()));
  }
  return energy;
}

bool TetherBody::AddToWorld(btMultiBodyDynamicsWorld* world) {
  auto* tether_world = dynamic_cast<TetherDynamicsWorld*>(world);
  if (springs_->mode() == SpringMode::kImplicit && !tether_world) return false;
  world_ = world;
  tether_world_ = tether_world;
  world->addMultiBody(body_.get());
  for (size_t i = 0; i < colliders_.size(); ++i)
    world->addCollisionObject(colliders_[i].get(), collider_groups_[i], kGroupStatic);
  if (springs_->mode() == SpringMode::kImplicitRows) world->addMultiBodyConstraint(springs_.get());
  if (springs_->mode() == SpringMode::kImplicit) tether_world->AddSprings(springs_.get());
  if (soft_contacts_) soft_contacts_->SetCollisionWorld(world, *body_);
  return true;
}

std::unique_ptr<TetherBody> BuildTether(const TetherParams& params, const CapsuleBody* capsule,
                                        const Eigen::Isometry3d& X_WR,
                                        const TetherBuildOptions& options, std::string* error) {
  const std::string invalid = ValidateTetherParams(params);
  if (!invalid.empty()) {
    *error = invalid;
    return nullptr;
  }
  std::unique_ptr<TetherBody> t(new TetherBody());
  t->disc_ = Discretize(params);
  t->anchor_fixed_ = options.anchor_fixed;
  t->options_ = options;
  t->friction_ = params.friction;
  const TetherDiscretization& d = t->disc_;
  const int N = d.links;
  const double l = d.link_length;
  const Eigen::Vector3d x_R = X_WR.linear().col(0);

  Eigen::Matrix3d R_KC_initial = RestRotationLinkToCapsule();
  if (capsule) {
    if (!(capsule->radius > 0) || !(capsule->length >= 2 * capsule->radius) || !(capsule->mass > 0)) {
      *error = "capsule: expected radius > 0, length >= 2 radius and mass > 0";
      return nullptr;
    }
    const Eigen::Vector3d p_WTail =
        capsule->X_WC.translation() - 0.5 * capsule->length * capsule->X_WC.linear().col(2);
    const Eigen::Vector3d p_WEnd = X_WR.translation() + params.length * x_R;
    const double gap = (p_WTail - p_WEnd).norm();
    if (gap > options.capsule_tolerance) {
      *error = "capsule.initial: the capsule's rear point is " + std::to_string(gap * 1e3) +
               " mm from the tether end (anchor + tether.length along the anchor's +x); expected <= " +
               std::to_string(options.capsule_tolerance * 1e3) + " mm";
      return nullptr;
    }
    R_KC_initial = X_WR.linear().transpose() * capsule->X_WC.linear();
  }

  const int tether_in_links = options.anchor_fixed ? N : N - 1;
  const int num_links = tether_in_links + (capsule ? 1 : 0);
  const btVector3 link_inertia = ToBullet(d.link_inertia);
  if (options.anchor_fixed) {
    t->body_ = std::make_unique<btMultiBody>(num_links, 0.0, btVector3(0, 0, 0), true, false);
    t->body_->setBasePos(ToBullet(Eigen::Vector3d(X_WR.translation())));
  } else {
    t->body_ = std::make_unique<btMultiBody>(num_links, d.link_mass, link_inertia, false, false);
    t->body_->setBasePos(ToBullet(Eigen::Vector3d(X_WR.translation() + 0.5 * l * x_R)));
  }
  btMultiBody* mb = t->body_.get();
  mb->setWorldToBaseRot(ToBaseQuat(X_WR.linear()));  // m_baseQuat is world -> base

  std::vector<ElasticJoint> elastic;
  const btQuaternion identity(0, 0, 0, 1);
  for (int k = options.anchor_fixed ? 0 : 1; k < N; ++k) {
    const int link = t->TetherLinkIndex(k);
    const int parent = link - 1;  // -1: base (the clamp, or tether link 0 for a free root)
    const btVector3 parent_com_to_pivot =
        (parent < 0 && options.anchor_fixed) ? btVector3(0, 0, 0) : btVector3(0.5 * l, 0, 0);
    mb->setupSpherical(link, d.link_mass, link_inertia, parent, identity, parent_com_to_pivot,
                       btVector3(0.5 * l, 0, 0), true);
    elastic.push_back({link,
                       Eigen::Vector3d(d.TorsionalStiffness(k), d.BendingStiffness(k), d.BendingStiffness(k)),
                       Eigen::Vector3d(d.TorsionalDamping(k), d.BendingDamping(k), d.BendingDamping(k))});
  }
  if (capsule) {
    t->capsule_link_ = num_links - 1;
    const Eigen::Vector3d I_C = capsule->inertia.isZero()
                                    ? (capsule->end_radius >= capsule->radius
                                           ? SolidCapsuleInertia(capsule->radius, capsule->length, capsule->mass)
                                           : SolidCylinderInertia(capsule->radius, capsule->length, capsule->mass))
                                    : capsule->inertia;
    // rotParentToThis rotates parent-frame vectors into the child frame at q = 0: R_CK.
    const Eigen::Matrix3d R_KC_rest = RestRotationLinkToCapsule();
    const Eigen::Matrix3d R_CK_rest = R_KC_rest.transpose();
    mb->setupSpherical(t->capsule_link_, capsule->mass, ToBullet(I_C), t->capsule_link_ - 1,
                       ToBullet(Eigen::Quaterniond(R_CK_rest)), btVector3(0.5 * l, 0, 0),
                       btVector3(0, 0, 0.5 * capsule->length), true);
    // the tether axis is Cz in the capsule frame: torsion about z, bending about x and y.
    elastic.push_back({t->capsule_link_,
                       Eigen::Vector3d(d.BendingStiffness(N), d.BendingStiffness(N), d.TorsionalStiffness(N)),
                       Eigen::Vector3d(d.BendingDamping(N), d.BendingDamping(N), d.TorsionalDamping(N))});
  }
  mb->finalizeMultiDof();
  mb->setLinearDamping(0);
  mb->setAngularDamping(0);
  mb->setMaxCoordinateVelocity(options.max_coordinate_velocity);
  mb->setHasSelfCollision(false);
  mb->setCanSleep(false);
  mb->setUseGyroTerm(true);
  if (capsule) {
    // initial capsule joint: R_KC_initial = R_KC_rest R(q).
    const Eigen::Quaterniond q(RestRotationLinkToCapsule().transpose() * R_KC_initial);
    const double quat[4] = {q.x(), q.y(), q.z(), q.w()};
    mb->setJointPosMultiDof(t->capsule_link_, quat);
  }

  // colliders
  auto add_collider = [&](int link, btCollisionShape* shape, double friction, int group) {
    t->shapes_.emplace_back(shape);
    auto col = std::make_unique<btMultiBodyLinkCollider>(mb, link);
    col->setCollisionShape(shape);
    col->setFriction(friction);
    col->setRestitution(0);
    col->setContactProcessingThreshold(options.contact_threshold);
    col->setActivationState(DISABLE_DEACTIVATION);
    if (link < 0)
      mb->setBaseCollider(col.get());
    else
      mb->getLink(link).m_collider = col.get();
    t->colliders_.push_back(std::move(col));
    t->collider_groups_.push_back(group);
  };
  if (options.soft_contacts && options.spring_mode != SpringMode::kImplicit) {
    *error = "tether: soft contacts are solved with the implicit joint springs (spring mode kImplicit)";
    return nullptr;
  }
  if (options.tether_collides && !options.soft_contacts) {
    for (int k = 0; k < N; ++k) {
      add_collider(t->TetherLinkIndex(k), new btCapsuleShapeX(d.radius, std::max(l - 2 * d.radius, 0.0)),
                   params.friction, kGroupTether);
    }
  }
  if (capsule && !options.soft_contacts) {
    btCollisionShape* shell = nullptr;
    if (capsule->end_radius >= capsule->radius) {
      shell = new btCapsuleShapeZ(capsule->radius, capsule->length - 2 * capsule->radius);
    } else {
      // the margin rounds the cylinder's rims and is embedded in its half extents (btCylinderShape
      // keeps the outer size when the margin changes): a flat-ended shell that lies flat on a
      // barrier, with the pitch-restoring moment of a line contact instead of a ball's point
      auto* cylinder = new btCylinderShapeZ(
          btVector3(capsule->radius, capsule->radius, capsule->length / 2));
      cylinder->setMargin(capsule->end_radius);
      shell = cylinder;
    }
    add_collider(t->capsule_link_, shell, capsule->friction, kGroupCapsule);
    t->colliders_.back()->setRollingFriction(capsule->rolling_friction);
    t->colliders_.back()->setSpinningFriction(capsule->spinning_friction);
  }
  t->springs_ = std::make_unique<JointSprings>(mb, std::move(elastic), options.spring_mode);
  if (options.soft_contacts) {
    std::vector<int> links;
    if (options.tether_collides)
      for (int k = 0; k < N; ++k) links.push_back(t->TetherLinkIndex(k));
    // contact points at most two tether diameters apart: with two per link, links of 60 mm (6 mm
    // tether) caught a post's edge with their free middle (tests/sim/physics_drag_test.cc)
    const int points_per_link = std::max(2, static_cast<int>(std::ceil(l / (4 * d.radius) - 1e-9)));
    std::vector<ContactShape> shapes =
        TetherLinkShapes(links, l, d.radius, params.friction, options.tether_contact_stiffness,
                         options.tether_contact_damping, points_per_link);
    if (capsule) {
      // the shell as the Bullet collider above describes it: a pill (two end-hemisphere centres,
      // radius = the shell radius) or a cylinder with rims rounded by end_radius
      ContactShape shell;
      shell.link = t->capsule_link_;
      const bool pill = capsule->end_radius >= capsule->radius;
      shell.kind = pill ? ContactShape::Kind::kSpheres : ContactShape::Kind::kRoundedCylinder;
      const double e = pill ? capsule->radius : capsule->end_radius;
      const double half = 0.5 * capsule->length - e;
      shell.centres_B = {Eigen::Vector3d(0, 0, -half), Eigen::Vector3d(0, 0, half)};
      shell.radius = e;
      shell.axis_B = Eigen::Vector3d::UnitZ();
      shell.rim_radius = capsule->radius - e;
      shell.stiffness = options.capsule_contact_stiffness;
      shell.damping = options.capsule_contact_damping;
      shell.friction = capsule->friction;
      shell.body = 1;
      t->capsule_contact_shape_ = static_cast<int>(shapes.size());
      shapes.push_back(shell);
    }
    t->soft_contacts_ = std::make_unique<SoftContacts>(std::move(shapes), options.soft_contact_obstacles,
                                                       options.friction_passes);
    // the shapes as the world's bodies: the tether's links as tubes along their axes, then the
    // shell, in chain order (and in the shapes' order)
    std::vector<ChainBody> bodies;
    for (int k = 0; k < static_cast<int>(links.size()); ++k) {
      ChainBody b;
      b.link = links[static_cast<std::size_t>(k)];
      b.axis_B = Eigen::Vector3d::UnitX();
      b.half_length = 0.5 * l;
      b.radius = d.radius;
      bodies.push_back(b);
    }
    if (capsule) {
      ChainBody b;
      b.link = t->capsule_link_;
      b.axis_B = Eigen::Vector3d::UnitZ();
      if (capsule->end_radius >= capsule->radius) {
        b.half_length = 0.5 * capsule->length - capsule->radius;
        b.radius = capsule->radius;
      } else {
        b.kind = ChainBody::Kind::kRoundedCylinder;
        b.half_length = 0.5 * capsule->length;
        b.radius = capsule->radius;
        b.rounding = capsule->end_radius;
      }
      bodies.push_back(b);
    }
    t->soft_contacts_->SetChainBodies(std::move(bodies), options.self_contacts && options.tether_collides);
    t->soft_contacts_->SetSelfPairFriction(options.tether_tether_friction, options.tether_capsule_friction);
    t->springs_->SetSoftContacts(t->soft_contacts_.get());
  }

  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
  mb->forwardKinematics(scratch_q, scratch_m);
  mb->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
  return t;
}

}  // namespace capsim::tether
