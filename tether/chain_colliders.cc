// The chain's bodies in the world's collision world and their pairs (see chain_colliders.h).
#include "tether/chain_colliders.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include <bullet/BulletCollision/BroadphaseCollision/btBroadphaseInterface.h>
#include <bullet/BulletCollision/BroadphaseCollision/btCollisionAlgorithm.h>
#include <bullet/BulletCollision/BroadphaseCollision/btOverlappingPairCache.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionWorld.h>
#include <bullet/BulletCollision/CollisionShapes/btCapsuleShape.h>
#include <bullet/BulletCollision/CollisionShapes/btCylinderShape.h>
#include <bullet/BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <bullet/BulletDynamics/Featherstone/btMultiBody.h>

#include "tether/bullet_convert.h"
#include "tether/collision_groups.h"

namespace capsim::tether {
namespace {

// The shape's frame S in the body's COM frame B: S's own axis (x for the segment's capsule shape,
// z for the cylinder) along axis_B.
btTransform ShapeInBody(const ChainBody& b) {
  const Eigen::Vector3d own = b.kind == ChainBody::Kind::kSegment ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond::FromTwoVectors(own, b.axis_B).toRotationMatrix();
  return ToBullet(X);
}

// Bullet's default near callback for every pair but the chain's (for worlds that have no near
// callback of their own).
void LeaveChainPairs(btBroadphasePair& pair, btCollisionDispatcher& dispatcher, const btDispatcherInfo& info) {
  if (IsChainPair(pair)) return;
  btCollisionDispatcher::defaultNearCallback(pair, dispatcher, info);
}

}  // namespace

bool IsChainPair(const btBroadphasePair& pair) {
  return ((pair.m_pProxy0->m_collisionFilterGroup | pair.m_pProxy1->m_collisionFilterGroup) & kGroupChain) != 0;
}

struct ChainColliders::Bullet {
  btCollisionWorld* world = nullptr;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btCollisionObject>> objects;
  std::vector<btTransform> X_BS;
  btManifoldArray manifolds;  // scratch
};

ChainColliders::ChainColliders(std::vector<ChainBody> bodies, bool self_pairs)
    : bodies_(std::move(bodies)), self_pairs_(self_pairs), bt_(std::make_unique<Bullet>()), near_statics_(bodies_.size()) {
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const ChainBody& b = bodies_[i];
    std::unique_ptr<btCollisionShape> shape;
    if (b.kind == ChainBody::Kind::kSegment) {
      shape = std::make_unique<btCapsuleShapeX>(b.radius, 2 * b.half_length);
    } else {
      auto cylinder = std::make_unique<btCylinderShapeZ>(btVector3(b.radius, b.radius, b.half_length));
      cylinder->setMargin(b.rounding);
      shape = std::move(cylinder);
    }
    auto object = std::make_unique<btCollisionObject>();
    object->setCollisionShape(shape.get());
    object->setUserIndex(static_cast<int>(i));
    object->setUserPointer(this);
    // posed by Find, pushed by nothing: the soft contacts apply what the pairs' points mean
    object->setCollisionFlags(object->getCollisionFlags() | btCollisionObject::CF_NO_CONTACT_RESPONSE);
    object->setActivationState(DISABLE_DEACTIVATION);
    bt_->X_BS.push_back(ShapeInBody(b));
    bt_->shapes.push_back(std::move(shape));
    bt_->objects.push_back(std::move(object));
  }
}

ChainColliders::~ChainColliders() {
  if (bt_->world)
    for (auto& o : bt_->objects) bt_->world->removeCollisionObject(o.get());
}

void ChainColliders::Pose(const btMultiBody& body) {
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const int link = bodies_[i].link;
    const btTransform& X_WB = link < 0 ? body.getBaseWorldTransform() : body.getLink(link).m_cachedWorldTransform;
    bt_->objects[i]->setWorldTransform(X_WB * bt_->X_BS[i]);
  }
}

void ChainColliders::AddToWorld(btCollisionWorld* world, int others, const btMultiBody& body) {
  if (bt_->world) throw std::logic_error("ChainColliders::AddToWorld: already in a world");
  auto* dispatcher = dynamic_cast<btCollisionDispatcher*>(world->getDispatcher());
  if (!dispatcher) throw std::logic_error("ChainColliders::AddToWorld: the world's dispatcher is not a btCollisionDispatcher");
  bt_->world = world;
  if (dispatcher->getNearCallback() == &btCollisionDispatcher::defaultNearCallback)
    dispatcher->setNearCallback(&LeaveChainPairs);
  const int mask = others | (self_pairs_ ? kGroupChain : 0);
  Pose(body);
  for (auto& o : bt_->objects) world->addCollisionObject(o.get(), kGroupChain, mask);
}

bool ChainColliders::in_world() const { return bt_->world != nullptr; }

void ChainColliders::Update(const btMultiBody& body, double grow, double max_gap) {
  self_contacts_.clear();
  guest_contacts_.clear();
  for (auto& near : near_statics_) near.clear();
  if (!bt_->world) throw std::logic_error("ChainColliders::Update: not in a collision world (AddToWorld)");
  btBroadphaseInterface* broadphase = bt_->world->getBroadphase();
  auto* dispatcher = static_cast<btCollisionDispatcher*>(bt_->world->getDispatcher());
  // Bullet grows every object's bounds by gContactBreakingThreshold (2 cm) for its broadphase: for
  // 20 mm links that pairs each with the three next on either side, and every pair costs a
  // narrowphase test each step. These bounds are grown by what the step can close.
  const btVector3 g(grow, grow, grow);
  Pose(body);
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    btCollisionObject* o = bt_->objects[i].get();
    btVector3 lo, hi;
    o->getCollisionShape()->getAabb(o->getWorldTransform(), lo, hi);
    broadphase->setAabb(o->getBroadphaseHandle(), lo - g, hi + g, dispatcher);
  }
  broadphase->calculateOverlappingPairs(dispatcher);
  // the manifolds made here keep points up to gContactBreakingThreshold (a speculative gap may be
  // larger than the shapes' relative threshold); Update keeps those within max_gap
  const int flags = dispatcher->getDispatcherFlags();
  dispatcher->setDispatcherFlags(0);
  btBroadphasePairArray& pairs = broadphase->getOverlappingPairCache()->getOverlappingPairArray();
  for (int k = 0; k < pairs.size(); ++k) {
    btBroadphasePair& pair = pairs[k];
    if (!IsChainPair(pair)) continue;
    const auto* o0 = static_cast<const btCollisionObject*>(pair.m_pProxy0->m_clientObject);
    const auto* o1 = static_cast<const btCollisionObject*>(pair.m_pProxy1->m_clientObject);
    const bool mine0 = o0->getUserPointer() == this, mine1 = o1->getUserPointer() == this;
    if (mine0 == mine1) {
      if (mine0) Narrowphase(pair, max_gap);
      continue;
    }
    const btBroadphaseProxy* other = mine0 ? pair.m_pProxy1 : pair.m_pProxy0;
    if (other->m_collisionFilterGroup & kGroupStatic)
      near_statics_[static_cast<std::size_t>((mine0 ? o0 : o1)->getUserIndex())].push_back(
          static_cast<const btCollisionObject*>(other->m_clientObject));
    else
      Narrowphase(pair, max_gap);
  }
  dispatcher->setDispatcherFlags(flags);
  std::sort(self_contacts_.begin(), self_contacts_.end(), [](const SelfContactPoint& x, const SelfContactPoint& y) {
    return x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  std::sort(guest_contacts_.begin(), guest_contacts_.end(), [](const GuestContact& x, const GuestContact& y) {
    return x.body != y.body ? x.body < y.body : x.guest->getBroadphaseHandle()->m_uniqueId < y.guest->getBroadphaseHandle()->m_uniqueId;
  });
}

void ChainColliders::Narrowphase(btBroadphasePair& pair, double max_gap) {
  auto* dispatcher = static_cast<btCollisionDispatcher*>(bt_->world->getDispatcher());
  const auto* o0 = static_cast<const btCollisionObject*>(pair.m_pProxy0->m_clientObject);
  const auto* o1 = static_cast<const btCollisionObject*>(pair.m_pProxy1->m_clientObject);
  const bool mine0 = o0->getUserPointer() == this, mine1 = o1->getUserPointer() == this;
  const int i0 = o0->getUserIndex(), i1 = o1->getUserIndex();
  if (mine0 && mine1 && std::abs(i0 - i1) <= 1) return;  // joined in the chain
  btCollisionDispatcher::defaultNearCallback(pair, *dispatcher, bt_->world->getDispatchInfo());
  if (!pair.m_algorithm) return;
  bt_->manifolds.resize(0);
  pair.m_algorithm->getAllContactManifolds(bt_->manifolds);
  const btManifoldPoint* deepest = nullptr;
  bool deepest_swapped = false;  // its manifold's body 0 is the pair's object 1
  for (int m = 0; m < bt_->manifolds.size(); ++m) {
    const btPersistentManifold* manifold = bt_->manifolds[m];
    for (int p = 0; p < manifold->getNumContacts(); ++p) {
      const btManifoldPoint& pt = manifold->getContactPoint(p);
      if (!deepest || pt.getDistance() < deepest->getDistance()) {
        deepest = &pt;
        deepest_swapped = manifold->getBody0() != o0;
      }
    }
  }
  if (deepest && !(mine0 && mine1)) {
    if (deepest->getDistance() < 0)
      guest_contacts_.push_back({mine0 ? o1 : o0, mine0 ? i0 : i1, -deepest->getDistance()});
  } else if (deepest && deepest->getDistance() <= max_gap) {
    SelfContactPoint c;
    // Bullet's normal points from the manifold's body 1 toward its body 0; a is the lower index
    const bool a_is_body0 = (i0 < i1) != deepest_swapped;
    c.a = std::min(i0, i1);
    c.b = std::max(i0, i1);
    c.distance = deepest->getDistance();
    const Eigen::Vector3d n = ToEigen(deepest->m_normalWorldOnB);
    c.normal_W = a_is_body0 ? n : Eigen::Vector3d(-n);
    c.point_a_W = ToEigen(a_is_body0 ? deepest->m_positionWorldOnA : deepest->m_positionWorldOnB);
    c.point_b_W = ToEigen(a_is_body0 ? deepest->m_positionWorldOnB : deepest->m_positionWorldOnA);
    self_contacts_.push_back(c);
  }
  // only this step's closest points: Bullet's persistent points, refreshed from the bodies'
  // material points, would stay up to gContactBreakingThreshold (2 cm) of sliding
  for (int m = 0; m < bt_->manifolds.size(); ++m) bt_->manifolds[m]->clearManifold();
}

}  // namespace capsim::tether
