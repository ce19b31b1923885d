// The tether's own collision world (see self_contacts.h).
#include "tether/self_contacts.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include <bullet/BulletCollision/BroadphaseCollision/btAxisSweep3.h>
#include <bullet/BulletCollision/BroadphaseCollision/btOverlappingPairCache.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionWorld.h>
#include <bullet/BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <bullet/BulletCollision/CollisionShapes/btCapsuleShape.h>
#include <bullet/BulletCollision/CollisionShapes/btCylinderShape.h>
#include <bullet/BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <bullet/BulletDynamics/Featherstone/btMultiBody.h>

#include "tether/bullet_convert.h"

namespace capsim::tether {
namespace {

// Guests' user indices start here (the chain's bodies are 0, 1, ...).
constexpr int kFirstGuest = 1 << 24;
constexpr int kMaxGuests = 64;  // an arm's links and the EPM

// Bodies joined in the chain (indices one apart) share their joint: never a contact; nor two
// guests (the arm's links touch each other at their joints).
struct SkipNeighbours : btOverlapFilterCallback {
  bool needBroadphaseCollision(btBroadphaseProxy* p0, btBroadphaseProxy* p1) const override {
    const int i = static_cast<const btCollisionObject*>(p0->m_clientObject)->getUserIndex();
    const int j = static_cast<const btCollisionObject*>(p1->m_clientObject)->getUserIndex();
    if (i >= kFirstGuest && j >= kFirstGuest) return false;
    return std::abs(i - j) > 1;
  }
};

// The shape's frame S in the body's COM frame B: S's own axis (x for the segment's capsule shape,
// z for the cylinder) along axis_B.
btTransform ShapeInBody(const SelfContactBody& b) {
  const Eigen::Vector3d own = b.kind == SelfContactBody::Kind::kSegment ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond::FromTwoVectors(own, b.axis_B).toRotationMatrix();
  return ToBullet(X);
}

// Bullet grows every object's bounds by gContactBreakingThreshold (2 cm) for its broadphase: for
// 20 mm links that pairs each with the three next on either side, and every pair costs a
// narrowphase test each step (a quarter of a colon step went here). This world grows them by the
// gap the step's contacts can close instead.
class TightWorld : public btCollisionWorld {
 public:
  using btCollisionWorld::btCollisionWorld;
  double margin = 0;  // m
  void updateAabbs() override {
    const btVector3 grow(margin, margin, margin);
    for (int i = 0; i < m_collisionObjects.size(); ++i) {
      btCollisionObject* o = m_collisionObjects[i];
      btVector3 lo, hi;
      o->getCollisionShape()->getAabb(o->getWorldTransform(), lo, hi);
      m_broadphasePairCache->setAabb(o->getBroadphaseHandle(), lo - grow, hi + grow, m_dispatcher1);
    }
  }
};

}  // namespace

struct SelfContacts::Bullet {
  // handles: the bodies and the guests to come
  explicit Bullet(int handles)
      : broadphase(btVector3(-50, -50, -50), btVector3(50, 50, 50),
                   static_cast<unsigned short>(std::min(handles, 65000)), nullptr, true) {}
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  // sweep and prune (its ends quantized to 1.5 mm, rounded outward): the chain moves a little
  // each step, so the sorted ends barely change; Bullet's dbvt cost 5 us more per step at 30 links
  btAxisSweep3 broadphase;
  SkipNeighbours filter;
  TightWorld world{&dispatcher, &broadphase, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btCollisionObject>> objects;
  std::vector<btTransform> X_BS;
  std::vector<std::unique_ptr<btCollisionObject>> guests;
};

SelfContacts::SelfContacts(std::vector<SelfContactBody> bodies)
    : bodies_(std::move(bodies)), bt_(std::make_unique<Bullet>(static_cast<int>(bodies_.size()) + kMaxGuests + 2)) {
  // the shapes' own breaking threshold (a fraction of their size) would drop a speculative gap:
  // points up to gContactBreakingThreshold apart are reported, Find keeps those within max_gap
  bt_->dispatcher.setDispatcherFlags(0);
  bt_->world.getPairCache()->setOverlapFilterCallback(&bt_->filter);
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const SelfContactBody& b = bodies_[i];
    std::unique_ptr<btCollisionShape> shape;
    if (b.kind == SelfContactBody::Kind::kSegment) {
      shape = std::make_unique<btCapsuleShapeX>(b.radius, 2 * b.half_length);
    } else {
      auto cylinder = std::make_unique<btCylinderShapeZ>(btVector3(b.radius, b.radius, b.half_length));
      cylinder->setMargin(b.rounding);
      shape = std::move(cylinder);
    }
    auto object = std::make_unique<btCollisionObject>();
    object->setCollisionShape(shape.get());
    object->setUserIndex(static_cast<int>(i));
    object->setActivationState(DISABLE_DEACTIVATION);
    bt_->world.addCollisionObject(object.get());
    bt_->X_BS.push_back(ShapeInBody(b));
    bt_->shapes.push_back(std::move(shape));
    bt_->objects.push_back(std::move(object));
  }
}

SelfContacts::~SelfContacts() {
  for (auto& o : bt_->objects) bt_->world.removeCollisionObject(o.get());
  for (auto& o : bt_->guests) bt_->world.removeCollisionObject(o.get());
}

int SelfContacts::AddGuest(const btCollisionShape* shape) {
  if (static_cast<int>(bt_->guests.size()) >= kMaxGuests)
    throw std::length_error("SelfContacts: more than " + std::to_string(kMaxGuests) + " guests");
  auto object = std::make_unique<btCollisionObject>();
  object->setCollisionShape(const_cast<btCollisionShape*>(shape));
  const int id = static_cast<int>(bt_->guests.size());
  object->setUserIndex(kFirstGuest + id);
  object->setCollisionFlags(object->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
  object->setActivationState(DISABLE_DEACTIVATION);
  bt_->world.addCollisionObject(object.get());
  bt_->guests.push_back(std::move(object));
  return id;
}

void SelfContacts::SetGuestPose(int guest, const Eigen::Isometry3d& X_WG) {
  bt_->guests[static_cast<std::size_t>(guest)]->setWorldTransform(ToBullet(X_WG));
}

void SelfContacts::Find(const btMultiBody& body, double max_gap, std::vector<SelfContactPoint>* out) {
  out->clear();
  guest_contacts_.clear();
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const int link = bodies_[i].link;
    const btTransform& X_WB = link < 0 ? body.getBaseWorldTransform() : body.getLink(link).m_cachedWorldTransform;
    bt_->objects[i]->setWorldTransform(X_WB * bt_->X_BS[i]);
  }
  bt_->world.margin = 0.5 * max_gap + 1e-4;  // each object's share of the gap, and 0.1 mm
  bt_->world.performDiscreteCollisionDetection();
  btDispatcher* d = bt_->world.getDispatcher();
  for (int m = 0; m < d->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = d->getManifoldByIndexInternal(m);
    const int i0 = manifold->getBody0()->getUserIndex(), i1 = manifold->getBody1()->getUserIndex();
    const btManifoldPoint* deepest = nullptr;
    for (int p = 0; p < manifold->getNumContacts(); ++p) {
      const btManifoldPoint& pt = manifold->getContactPoint(p);
      if (!deepest || pt.getDistance() < deepest->getDistance()) deepest = &pt;
    }
    if (!deepest) continue;
    if (i0 >= kFirstGuest || i1 >= kFirstGuest) {
      if (deepest->getDistance() < 0)
        guest_contacts_.push_back({std::max(i0, i1) - kFirstGuest, std::min(i0, i1), -deepest->getDistance()});
      continue;
    }
    if (!(deepest->getDistance() <= max_gap)) continue;
    SelfContactPoint c;
    // Bullet's normal points from body 1 toward body 0
    const bool swap = i0 > i1;
    c.a = swap ? i1 : i0;
    c.b = swap ? i0 : i1;
    c.distance = deepest->getDistance();
    const Eigen::Vector3d n = ToEigen(deepest->m_normalWorldOnB);
    c.normal_W = swap ? Eigen::Vector3d(-n) : n;
    c.point_a_W = ToEigen(swap ? deepest->m_positionWorldOnB : deepest->m_positionWorldOnA);
    c.point_b_W = ToEigen(swap ? deepest->m_positionWorldOnA : deepest->m_positionWorldOnB);
    out->push_back(c);
  }
  // only this step's closest points: Bullet's persistent points, refreshed from the bodies'
  // material points, would stay up to gContactBreakingThreshold (2 cm) of sliding
  for (int m = 0; m < d->getNumManifolds(); ++m) d->getManifoldByIndexInternal(m)->clearManifold();
  std::sort(out->begin(), out->end(), [](const SelfContactPoint& x, const SelfContactPoint& y) {
    return x.a != y.a ? x.a < y.a : x.b < y.b;
  });
}

}  // namespace capsim::tether
