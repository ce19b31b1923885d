// The physics world: Bullet set-up, the per-step magnetic callback and the state checks
// (see world.h). The magnetic wrench (magnetics::CalcWrench) acts on the capsule magnet centre Cm;
// Bullet applies link forces at the COM, so the torque gets the moment of the offset:
//   tau_Ccm = tau_Cm + (p_WCm - p_WCcm) x f.
// The reaction on the EPM is -f at the EPM centre Eo with torque -(tau_Cm + (p_WCm - p_WEo) x f)
// (Newton's third law for the pair; the total angular momentum about any point is conserved).
#include "sim/world.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <bullet/BulletCollision/BroadphaseCollision/btAxisSweep3.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <bullet/BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <bullet/BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <bullet/BulletCollision/CollisionShapes/btBoxShape.h>
#include <bullet/BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <bullet/BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <bullet/BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include "tether/bullet_convert.h"
#include "scene/pair_friction.h"
#include "scene/scene_error.h"
#include "scene/scene_yaml.h"
#include "sim/barrier_shape.h"
#include "sim/mesh_culled_pairs.h"
#include "tether/sphere_query.h"

namespace capsim::sim {
namespace {

btScalar MinFriction(const btCollisionObject* a, const btCollisionObject* b) {
  return std::min(a->getFriction(), b->getFriction());
}

// Rolling and spinning resistance are properties of the capsule's contact (lengths, m) and the
// static boxes carry none: the pair gets the larger one, not Bullet's default product with the
// other body's sliding friction (which would make capsule.rolling_friction mean something else on
// every barrier).
btScalar MaxRollingFriction(const btCollisionObject* a, const btCollisionObject* b) {
  return std::max(a->getRollingFriction(), b->getRollingFriction());
}
btScalar MaxSpinningFriction(const btCollisionObject* a, const btCollisionObject* b) {
  return std::max(a->getSpinningFriction(), b->getSpinningFriction());
}

// The soft contacts' boxes: the floor, then the barriers in scene order.
constexpr int kFirstBarrier = 1;

// The scene loader checks the capsule's start against boxes (scene/scene_loader.cc); here against
// every other shape, through Bullet's narrowphase: the shell as spheres of its radius along its
// axis (a pill: the shell contains it), 9 of them, 1/8 of the axis apart.
void CheckCapsuleStartsOutside(const Scene& scene, const std::vector<tether::ContactObstacle>& obstacles,
                               btCollisionDispatcher* dispatcher, const std::string& where) {
  constexpr double kPenetrationTolerance = 1e-4;  // m, as the loader's
  btDispatcherInfo info;
  const Eigen::Isometry3d X_WC = scene.capsule.initial.ToIsometry();
  const double half = std::max(0.0, 0.5 * scene.capsule.length - scene.capsule.radius);
  std::vector<tether::SphereContact> hits;
  for (std::size_t b = 0; b < obstacles.size(); ++b) {
    if (obstacles[b].box) continue;
    double depth = 0;
    for (int k = 0; k <= 8; ++k) {
      hits.clear();
      tether::QuerySphere(dispatcher, info, *obstacles[b].object, X_WC * Eigen::Vector3d(0, 0, (k / 4.0 - 1) * half),
                          scene.capsule.radius, 0, 1, &hits,
                          obstacles[b].triangle_normals_W.empty() ? nullptr : &obstacles[b].triangle_normals_W);
      if (!hits.empty()) depth = std::max(depth, -hits[0].distance);
    }
    if (depth > kPenetrationTolerance) {
      const std::string name = b == 0 ? scene.floor.name : scene.barriers[b - 1].name;
      throw SceneError(where + ": capsule.initial: the capsule starts " + scene_yaml::FormatNumber(depth * 1e3) +
                       " mm inside '" + name + "' (at most " + scene_yaml::FormatNumber(kPenetrationTolerance * 1e3) +
                       " mm allowed)");
    }
  }
}

}  // namespace

struct World::Bullet {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  // sweep and prune over the world's objects' sorted bounds: the tether's shapes move a little
  // each step, so the sorted ends barely change, and its pairs are those of bounds that overlap
  // (a dbvt's pairs are those of its fattened leaves: every link's next three on either side)
  std::unique_ptr<btBroadphaseInterface> broadphase;
  btMultiBodyConstraintSolver solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::vector<BarrierShape> shapes;  // per statics
  std::vector<std::unique_ptr<btCollisionObject>> statics;
};

const char* StepStatusName(StepStatus s) {
  switch (s) {
    case StepStatus::kOk: return "ok";
    case StepStatus::kNonFinite: return "non-finite state";
    case StepStatus::kBlowUp: return "blow-up";
    case StepStatus::kOutOfWorld: return "left the world";
    case StepStatus::kBadMagnetInput: return "bad magnet input";
    case StepStatus::kArmContact: return "arm contact";
  }
  return "?";
}

World::World(const Scene& scene, const ArmModel* arm, const WorldOptions& options)
    : bt_(std::make_unique<Bullet>()), options_(options) {
  const std::string where = scene.file.empty() ? std::string("scene") : scene.file;
  {
    // handles: the floor, the barriers, the tether's links, its base and the capsule, the arm's
    // links and the EPM; bounds quantized to 0.5 um over +-1 km (beyond it a body is clamped to the
    // edge: still paired, only less tightly)
    constexpr double kHalfSpan = 1000;
    constexpr int kArmHandles = 256;
    const auto handles = static_cast<unsigned int>(scene.barriers.size() + scene.tether.params.links + 3 + kArmHandles);
    bt_->broadphase = std::make_unique<bt32BitAxisSweep3>(btVector3(-kHalfSpan, -kHalfSpan, -kHalfSpan),
                                                          btVector3(kHalfSpan, kHalfSpan, kHalfSpan), handles);
  }
  dt_ = scene.physics.dt;
  gravity_ = scene.physics.gravity;
  model_ = scene.magnetics.model;
  magnets_.epm = scene.epm;
  magnets_.capsule = scene.capsule.magnet;
  magnets_.exact_axial_nodes = scene.magnetics.exact_axial_nodes;
  magnets_.exact_azimuthal_nodes = scene.magnetics.exact_azimuthal_nodes;
  p_CcmCm_C_ = scene.capsule.magnet_offset;
  if (!(dt_ > 0)) throw SceneError(where + ": physics.dt: expected > 0");

  gCalculateCombinedFrictionCallback = &MinFriction;
  gCalculateCombinedRollingFrictionCallback = &MaxRollingFriction;
  gCalculateCombinedSpinningFrictionCallback = &MaxSpinningFriction;
  bt_->world = std::make_unique<tether::TetherDynamicsWorld>(&bt_->dispatcher, bt_->broadphase.get(),
                                                              &bt_->solver, &bt_->config);
  btMultiBodyDynamicsWorld* w = bt_->world.get();
  InstallMeshCulledNearCallback(&bt_->dispatcher);
  w->setGravity(ToBullet(gravity_));
  btContactSolverInfo& info = w->getSolverInfo();
  info.m_numIterations = scene.physics.solver_iterations;
  // two friction rows per contact (default is one: sliding along the other tangent would be
  // free), and warm-started articulated rows: the fixed point of the implicit spring rows is then
  // the exact statics even when Gauss-Seidel has not converged within one step.
  info.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS | SOLVER_USE_ARTICULATED_WARMSTARTING;
  info.m_solverMode &= ~SOLVER_RANDMIZE_ORDER;
  info.m_articulatedWarmstartingFactor = 1;

  // the floor and the barriers: Bullet shapes of any kind (sim/barrier_shape.h)
  world_box_.setEmpty();
  std::vector<tether::ContactObstacle> obstacles;  // for the soft contacts, floor first
  auto add_static = [&](const BarrierSpec& spec, const std::string& field, bool barrier) {
    BarrierShape shape = MakeBarrierShape(spec, where + ": " + field);
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(shape.shape.get());
    const Eigen::Isometry3d X = spec.pose.ToIsometry();
    obj->setWorldTransform(ToBullet(X));
    obj->setFriction(spec.friction);
    obj->setRestitution(0);
    obj->setContactProcessingThreshold(options.contact_threshold);
    if (shape.bound) SetMeshBound(obj.get(), shape.bound.get());
    w->addCollisionObject(obj.get(), tether::kGroupStatic,
                          tether::kGroupTether | tether::kGroupCapsule | tether::kGroupChain | kGroupArm);
    static_names_.push_back(spec.name);
    if (spec.shape != BarrierSpec::Shape::kPlane) {  // a plane has no bounds
      btVector3 lo, hi;
      shape.shape->getAabb(obj->getWorldTransform(), lo, hi);
      world_box_.extend(ToEigen(lo));
      world_box_.extend(ToEigen(hi));
    }
    tether::ContactObstacle o;
    o.object = std::shared_ptr<const btCollisionObject>(std::shared_ptr<void>(), obj.get());  // the world's
    o.friction = spec.friction;
    for (const PairFriction& p : {FrictionOfPair(scene, "tether", spec.name), FrictionOfPair(scene, "capsule", spec.name)})
      if (p.listed) o.pair_friction[p.a == "tether" ? 0 : 1] = p.friction;
    if (spec.shape == BarrierSpec::Shape::kBox) {
      tether::ContactBox c;
      c.X_WB = X;
      c.half_extents = 0.5 * spec.size;
      c.friction = spec.friction;
      o.box = c;
    } else if (spec.shape == BarrierSpec::Shape::kCylinder) {
      tether::ContactCylinder c;
      c.X_WB = X;
      c.radius = spec.radius;
      c.half_length = 0.5 * spec.length;
      c.rounding = shape.shape->getMargin();
      o.cylinder = c;
    }
    for (const Eigen::Vector3d& n : shape.triangle_normals_B) o.triangle_normals_W.push_back(X.linear() * n);
    obstacles.push_back(o);
    if (barrier) barrier_objects_.push_back(obj.get());
    bt_->statics.push_back(std::move(obj));
    bt_->shapes.push_back(std::move(shape));
  };
  add_static(scene.floor, "floor", false);
  for (std::size_t i = 0; i < scene.barriers.size(); ++i)
    add_static(scene.barriers[i], scene_yaml::Index("barriers", i), true);
  CheckCapsuleStartsOutside(scene, obstacles, &bt_->dispatcher, where);
  world_box_.extend(scene.capsule.initial.position);
  world_box_.extend(scene.tether.anchor.position);
  world_box_.min().array() -= options.world_margin;
  world_box_.max().array() += options.world_margin;

  // tether + capsule
  const tether::TetherParams& tp = scene.tether.params;
  tether::CapsuleBody cb;
  cb.radius = scene.capsule.radius;
  cb.length = scene.capsule.length;
  cb.end_radius = scene.capsule.end_radius > 0 ? scene.capsule.end_radius : scene.capsule.radius;
  cb.mass = scene.capsule.mass;
  cb.inertia = scene.capsule.inertia;
  cb.friction = scene.capsule.friction;
  cb.rolling_friction = scene.capsule.rolling_friction;
  cb.spinning_friction = scene.capsule.spinning_friction;
  cb.X_WC = scene.capsule.initial.ToIsometry();
  tether::TetherBuildOptions to;
  to.spring_mode = options.spring_mode;
  to.anchor_fixed = scene.tether.anchor_fixed;
  to.contact_threshold = options.contact_threshold;
  // the soft contacts are solved inside the implicit spring pass; the other spring modes (kept for
  // comparisons in tests) fall back to Bullet's contacts (world.h)
  to.soft_contacts = scene.physics.soft_contact && options.spring_mode == tether::SpringMode::kImplicit;
  if (to.soft_contacts && scene.capsule.rolling_resistance_given)
    throw SceneError(where + ": capsule.rolling_friction / spinning_friction: expected only with physics.contact: bullet (the soft contacts have no rolling resistance)");
  static_assert(PhysicsSpec::kMaxFrictionPasses == tether::SoftContacts::kMaxPasses);
  to.friction_passes = scene.physics.friction_passes;
  to.self_contacts = scene.tether.self_contact;
  if (const PairFriction p = FrictionOfPair(scene, "tether", "tether"); p.listed) to.tether_tether_friction = p.friction;
  if (const PairFriction p = FrictionOfPair(scene, "tether", "capsule"); p.listed) to.tether_capsule_friction = p.friction;
  to.tether_contact_stiffness = scene.tether.contact_stiffness;
  to.tether_contact_damping = scene.tether.contact_damping;
  to.capsule_contact_stiffness = scene.capsule.contact_stiffness;
  to.capsule_contact_damping = scene.capsule.contact_damping;
  to.soft_contact_obstacles = std::move(obstacles);  // index 0 the floor; barriers from kFirstBarrier
  std::string error;
  tether_ = tether::BuildTether(tp, &cb, scene.tether.anchor.ToIsometry(), to, &error);
  if (!tether_) throw SceneError(where + ": " + error);
  if (!tether_->AddToWorld(w)) throw SceneError(where + ": tether: the spring mode needs a TetherDynamicsWorld");

  // arm
  X_WE_fixed_ = Eigen::Isometry3d::Identity();
  X_WE_fixed_.translation() = Eigen::Vector3d(0, 0, 10);
  if (arm) {
    const int n = arm->chain.dof();
    Eigen::VectorXd q0 = scene.arm.q0.size() == n ? scene.arm.q0 : Eigen::VectorXd::Zero(n);
    Eigen::VectorXd limits(n);
    for (int i = 0; i < n; ++i) {
      limits[i] = arm->chain.joints[i].max_velocity;
      if (scene.arm.joint_speed_limit > 0) limits[i] = std::min(limits[i], scene.arm.joint_speed_limit);
      if (!(limits[i] > 0)) throw SceneError(where + ": arm: joint " + arm->chain.joints[i].name + " has no speed limit > 0");
    }
    arm_ = std::make_unique<ArmBody>(arm->chain, arm->inertials, q0, limits);
    q_target_ = q0;
    if (!scene.arm.urdf.empty()) {
      // the links' collision geometry; the chain itself is the scene's (its base and EPM mount)
      arm_links_ = LoadUrdfArm(scene.arm.urdf).links;
      // with the soft contacts, the tether's and the capsule's pairs with the arm are the chain's
      // (kGroupChain), which reports the arm's penetrations as guests'
      arm_colliders_ = std::make_unique<ArmColliders>(
          arm_links_, w, kGroupArm,
          tether::kGroupStatic | tether::kGroupTether | tether::kGroupCapsule | tether::kGroupChain);
      PoseArmColliders();
      stop_on_arm_contact_ = scene.arm.stop_on_contact;
    }
  }
  tether_->RefreshKinematics();
}

World::~World() {
  tether_.reset();  // removes itself (and its self contacts' shapes) from the Bullet world first
  arm_colliders_.reset();
  for (auto& obj : bt_->statics) bt_->world->removeCollisionObject(obj.get());
}

btMultiBodyDynamicsWorld* World::bullet_world() const { return bt_->world.get(); }

void World::SetJointTargets(const Eigen::VectorXd& q_target) {
  if (arm_ && q_target.size() == arm_->dof()) q_target_ = q_target;
}

void World::SetEpmPose(const Eigen::Isometry3d& X_WE) { X_WE_fixed_ = X_WE; }

Eigen::VectorXd World::q() const { return arm_ ? arm_->q() : Eigen::VectorXd(); }
Eigen::Isometry3d World::X_WE() const { return arm_ ? arm_->EpmPose() : X_WE_fixed_; }
Eigen::Isometry3d World::X_WC() const { return tether_->LinkPose(tether_->capsule_link()); }

Eigen::Vector3d World::v_WC() const {
  const btMultiBody* mb = tether_->multibody();
  const int n = mb->getNumLinks();
  std::vector<btVector3> omega(n + 1), vel(n + 1);
  mb->compTreeLinkVelocities(omega.data(), vel.data());
  // link-frame velocities; rotate into W.
  return X_WC().linear() * ToEigen(vel[tether_->capsule_link() + 1]);
}

Eigen::Vector3d World::w_WC() const {
  const btMultiBody* mb = tether_->multibody();
  const int n = mb->getNumLinks();
  std::vector<btVector3> omega(n + 1), vel(n + 1);
  mb->compTreeLinkVelocities(omega.data(), vel.data());
  return X_WC().linear() * ToEigen(omega[tether_->capsule_link() + 1]);
}

Eigen::Vector3d World::p_WCm() const { return X_WC() * p_CcmCm_C_; }

void World::ApplyMagneticWrench(StepResult* result) {
  const Eigen::Isometry3d X_WE_now = X_WE();
  const Eigen::Isometry3d X_WC_now = X_WC();
  const Eigen::Vector3d p_WCm_now = X_WC_now * p_CcmCm_C_;
  const Eigen::Vector3d p = p_WCm_now - X_WE_now.translation();
  const Eigen::Vector3d ma_hat = X_WE_now.linear().col(2);
  const Eigen::Vector3d mc_hat = X_WC_now.linear().col(2);
  const char* bad = magnetics::ValidateWrenchInput(magnets_, p, ma_hat, mc_hat);
  if (bad && bad[0]) {
    result->status = StepStatus::kBadMagnetInput;
    result->message = "step " + std::to_string(steps_) + ": capsule magnet: " + bad;
    return;
  }
  wrench_ = magnetics::CalcWrench(model_, magnets_, p, ma_hat, mc_hat);
  const Eigen::Vector3d torque_com =
      wrench_.torque + (p_WCm_now - X_WC_now.translation()).cross(wrench_.force);
  btMultiBody* mb = tether_->multibody();
  mb->addLinkForce(tether_->capsule_link(), ToBullet(wrench_.force));
  mb->addLinkTorque(tether_->capsule_link(), ToBullet(torque_com));
  reaction_.force = -wrench_.force;
  reaction_.torque = -(wrench_.torque + p.cross(wrench_.force));
}

StepResult World::Step() {
  StepResult result;
  if (arm_) arm_->ServoStep(q_target_, dt_);
  // the arm's colliders where the servo put it: this step's collision detection sees them there
  if (arm_colliders_) PoseArmColliders();
  ApplyMagneticWrench(&result);
  if (!result.ok()) return result;
  tether_->springs()->ApplyExplicitTorques();
  bt_->world->stepSimulation(dt_, 0, dt_);
  ++steps_;
  time_ = steps_ * dt_;
  tether_->RefreshKinematics();
  CheckState(&result);
  if (result.ok()) CheckArmContacts(&result);
  return result;
}

void World::PoseArmColliders() {
  arm_colliders_->SetPoses(CalcUrdfLinkPoses(arm_->chain(), arm_links_, arm_->q()));
}

std::string World::LinkName(int link) const {
  if (link == tether_->capsule_link()) return "capsule";
  return "tether link " + std::to_string(tether_->anchor_fixed() ? link : link + 1);
}

std::string World::BodyName(const btCollisionObject* object) const {
  for (std::size_t i = 0; i < bt_->statics.size(); ++i) {
    if (bt_->statics[i].get() == object) return static_names_[i];
  }
  if (const auto* collider = btMultiBodyLinkCollider::upcast(object)) {
    if (collider->m_multiBody == tether_->multibody()) return LinkName(collider->m_link);
  }
  return "another body";
}

void World::CheckArmContacts(StepResult* result) {
  if (!arm_colliders_) return;
  std::vector<ArmContact> contacts = arm_colliders_->Contacts();
  const tether::SoftContacts* soft = tether_->soft_contacts();
  if (const tether::ChainColliders* chain = soft ? soft->chain() : nullptr) {
    // the tether and the capsule: their pairs with the arm are the chain's
    for (const tether::ChainColliders::GuestContact& g : chain->guest_contacts()) {
      const int k_arm = arm_colliders_->IndexOf(g.guest);
      if (k_arm < 0) continue;
      ArmContact c;
      c.link = arm_colliders_->name(k_arm);
      c.other_name = LinkName(chain->bodies()[static_cast<std::size_t>(g.body)].link);
      c.depth = g.depth;
      contacts.push_back(c);
    }
  }
  if (contacts.empty()) return;
  const ArmContact* deepest = &contacts.front();
  for (const ArmContact& c : contacts) {
    if (c.depth > deepest->depth) deepest = &c;
  }
  char depth_mm[32];
  std::snprintf(depth_mm, sizeof depth_mm, "%.3g", 1e3 * deepest->depth);
  char t[32];
  std::snprintf(t, sizeof t, "%.3f", time_);
  const std::string other = deepest->other ? BodyName(deepest->other) : deepest->other_name;
  const std::string what = "link '" + deepest->link + "' touched '" + other +
                           "' at t = " + t + " s, depth " + depth_mm + " mm";
  ++arm_contacts_.steps;
  if (arm_contacts_.first.empty()) arm_contacts_.first = what;
  arm_contacts_.max_depth = std::max(arm_contacts_.max_depth, deepest->depth);
  if (stop_on_arm_contact_) {
    result->status = StepStatus::kArmContact;
    result->message = "step " + std::to_string(steps_) + ": " + what +
                      " (arm.on_contact: stop; report goes on and counts the contacts)";
  }
}

void World::CheckState(StepResult* result) const {
  const btMultiBody* mb = tether_->multibody();
  const std::string step = "step " + std::to_string(steps_) + " (t = " + std::to_string(time_) + " s): ";
  const btScalar* v = mb->getVelocityVector();
  const int nv = 6 + mb->getNumDofs();
  for (int i = 0; i < nv; ++i) {
    if (!std::isfinite(v[i])) {
      result->status = StepStatus::kNonFinite;
      result->message = step + "non-finite velocity";
      return;
    }
  }
  for (int link = -1; link < mb->getNumLinks(); ++link) {
    const int first = link < 0 ? 0 : 6 + mb->getLink(link).m_dofOffset;
    const int count = link < 0 ? (mb->hasFixedBase() ? 0 : 6) : mb->getLink(link).m_dofCount;
    for (int i = first; i < first + count; ++i) {
      if (std::abs(v[i]) > options_.blow_up_rate) {
        result->status = StepStatus::kBlowUp;
        result->message = step + LinkName(link) + ": generalized speed " + std::to_string(v[i]) +
                          " above the blow-up threshold " + std::to_string(options_.blow_up_rate);
        return;
      }
    }
    const Eigen::Vector3d p = tether_->LinkPosition(link);
    if (!p.allFinite()) {
      result->status = StepStatus::kNonFinite;
      result->message = step + LinkName(link) + ": non-finite position";
      return;
    }
  }
  const Eigen::Vector3d p_c = X_WC().translation();
  if (!world_box_.contains(p_c)) {
    result->status = StepStatus::kOutOfWorld;
    result->message = step + "capsule at (" + std::to_string(p_c.x()) + ", " + std::to_string(p_c.y()) +
                      ", " + std::to_string(p_c.z()) + ") m left the world box";
  }
}

Eigen::Vector3d World::ContactForceOn(const btCollisionObject* body_filter, bool barriers_only) const {
  // Force exerted by the moving bodies (or only body_filter) on static geometry. Bullet's contact
  // normal n points from B to A; the normal impulse pushes A along +n; friction impulses act on A
  // along the lateral directions.
  Eigen::Vector3d impulse = Eigen::Vector3d::Zero();
  btDispatcher* dispatcher = bt_->world->getDispatcher();
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    const btCollisionObject* a = manifold->getBody0();
    const btCollisionObject* b = manifold->getBody1();
    auto is_static = [&](const btCollisionObject* o) {
      if (barriers_only) return std::find(barrier_objects_.begin(), barrier_objects_.end(), o) != barrier_objects_.end();
      for (const auto& s : bt_->statics) if (s.get() == o) return true;
      return false;
    };
    double sign;  // +1: A is the static object (force on it = impulse on A)
    const btCollisionObject* mover;
    if (is_static(a)) { sign = 1; mover = b; }
    else if (is_static(b)) { sign = -1; mover = a; }
    else continue;
    if (body_filter && mover != body_filter) continue;
    for (int c = 0; c < manifold->getNumContacts(); ++c) {
      const btManifoldPoint& pt = manifold->getContactPoint(c);
      const Eigen::Vector3d on_a = ToEigen(pt.m_normalWorldOnB) * pt.m_appliedImpulse +
                                   ToEigen(pt.m_lateralFrictionDir1) * pt.m_appliedImpulseLateral1 +
                                   ToEigen(pt.m_lateralFrictionDir2) * pt.m_appliedImpulseLateral2;
      impulse += sign * on_a;
    }
  }
  return impulse / dt_;
}

Eigen::Vector3d World::BarrierContactForce() const {
  Eigen::Vector3d f = ContactForceOn(nullptr, true);
  if (const tether::SoftContacts* soft = tether_->soft_contacts())
    for (int b = kFirstBarrier; b < static_cast<int>(soft->obstacles().size()); ++b) f += soft->ForceOnObstacle(b);
  return f;
}
Eigen::Vector3d World::CapsuleContactForce() const {
  if (const tether::SoftContacts* soft = tether_->soft_contacts()) {
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    if (tether_->capsule_contact_shape() < 0) return f;
    for (int b = 0; b < static_cast<int>(soft->obstacles().size()); ++b)
      f += soft->ForceOnObstacle(b, tether_->capsule_contact_shape());
    return f;
  }
  return ContactForceOn(tether_->capsule_collider(), false);
}

int World::ContactPoints() const {
  int points = 0;
  btDispatcher* dispatcher = bt_->world->getDispatcher();
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    for (int c = 0; c < manifold->getNumContacts(); ++c)
      if (manifold->getContactPoint(c).getDistance() <= manifold->getContactProcessingThreshold()) ++points;
  }
  if (const tether::SoftContacts* soft = tether_->soft_contacts()) points += soft->ActiveContacts();
  return points;
}

double World::MaxBarrierPenetration() const {
  double depth = 0;
  btDispatcher* dispatcher = bt_->world->getDispatcher();
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    const bool barrier =
        std::find(barrier_objects_.begin(), barrier_objects_.end(), manifold->getBody0()) != barrier_objects_.end() ||
        std::find(barrier_objects_.begin(), barrier_objects_.end(), manifold->getBody1()) != barrier_objects_.end();
    if (!barrier) continue;
    for (int c = 0; c < manifold->getNumContacts(); ++c)
      depth = std::max(depth, -static_cast<double>(manifold->getContactPoint(c).getDistance()));
  }
  if (const tether::SoftContacts* soft = tether_->soft_contacts())
    for (int b = kFirstBarrier; b < static_cast<int>(soft->obstacles().size()); ++b)
      depth = std::max(depth, soft->MaxPenetration(b));
  return depth;
}

TetherEnergy World::Energy() const {
  TetherEnergy e;
  e.kinetic = tether_->KineticEnergy();
  e.gravity = tether_->GravityEnergy(gravity_);
  e.elastic = tether_->ElasticEnergy();
  if (const tether::SoftContacts* soft = tether_->soft_contacts()) e.elastic += soft->ElasticEnergy();
  return e;
}

std::uint64_t World::StateHash() const {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](double x) {
    unsigned char bytes[sizeof(double)];
    std::memcpy(bytes, &x, sizeof(double));
    for (unsigned char byte : bytes) {
      h ^= byte;
      h *= 1099511628211ull;
    }
  };
  const btMultiBody* mb = tether_->multibody();
  for (int i = 0; i < 3; ++i) mix(mb->getBasePos()[i]);
  for (int i = 0; i < 4; ++i) mix(mb->getWorldToBaseRot()[i]);
  for (int link = 0; link < mb->getNumLinks(); ++link) {
    const btScalar* q = mb->getJointPosMultiDof(link);
    for (int i = 0; i < mb->getLink(link).m_posVarCount; ++i) mix(q[i]);
  }
  const btScalar* v = mb->getVelocityVector();
  for (int i = 0; i < 6 + mb->getNumDofs(); ++i) mix(v[i]);
  if (arm_) {
    for (int i = 0; i < arm_->dof(); ++i) mix(arm_->q()[i]), mix(arm_->qd()[i]);
  }
  mix(time_);
  return h;
}

}  // namespace capsim::sim
