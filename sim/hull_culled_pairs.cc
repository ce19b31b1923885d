// The hull test before Bullet's mesh narrowphase (see hull_culled_pairs.h).
#include "sim/hull_culled_pairs.h"

#include <bullet/BulletCollision/BroadphaseCollision/btCollisionAlgorithm.h>
#include <bullet/BulletCollision/BroadphaseCollision/btOverlappingPairCache.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <bullet/BulletCollision/CollisionShapes/btCompoundShape.h>
#include <bullet/BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <bullet/BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <bullet/BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <bullet/BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <bullet/BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <bullet/BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

namespace capsim::sim {
namespace {

// A tag on the user index: the user pointer is a mesh hull (no other use of either here).
constexpr int kMeshHullTag = 0x4d485348;  // "MHSH"

const btConvexHullShape* HullOf(const btCollisionObject* o) {
  return o->getUserIndex() == kMeshHullTag ? static_cast<const btConvexHullShape*>(o->getUserPointer()) : nullptr;
}

// Whether the convex shape at X may come within `reach` of the hull at X_hull (GJK distance,
// margins included; a penetration counts as near).
bool Near(const btConvexShape* shape, const btTransform& X, const btConvexHullShape* hull,
          const btTransform& X_hull, double reach) {
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;
  btGjkPairDetector gjk(shape, hull, &simplex, &epa);
  btGjkPairDetector::ClosestPointInput input;
  input.m_transformA = X;
  input.m_transformB = X_hull;
  btPointCollector result;
  gjk.getClosestPoints(input, result, nullptr);
  return !result.m_hasResult || result.m_distance < reach;
}

// Whether any part of `body` may come within reach of the mesh's hull.
bool MayTouch(const btCollisionObject* body, const btCollisionObject* mesh, const btConvexHullShape* hull) {
  // the manifold keeps points within the breaking threshold; the arm's contacts count from 0
  // depth: within a millimetre is near enough to hand the pair on
  constexpr double kReach = 1e-3;
  const btCollisionShape* shape = body->getCollisionShape();
  if (shape->isCompound()) {
    const auto* compound = static_cast<const btCompoundShape*>(shape);
    for (int i = 0; i < compound->getNumChildShapes(); ++i) {
      const btCollisionShape* child = compound->getChildShape(i);
      if (!child->isConvex()) return true;
      if (Near(static_cast<const btConvexShape*>(child), body->getWorldTransform() * compound->getChildTransform(i),
               hull, mesh->getWorldTransform(), kReach))
        return true;
    }
    return false;
  }
  if (!shape->isConvex()) return true;
  return Near(static_cast<const btConvexShape*>(shape), body->getWorldTransform(), hull, mesh->getWorldTransform(), kReach);
}

void HullCulledNearCallback(btBroadphasePair& pair, btCollisionDispatcher& dispatcher, const btDispatcherInfo& info) {
  const auto* a = static_cast<const btCollisionObject*>(pair.m_pProxy0->m_clientObject);
  const auto* b = static_cast<const btCollisionObject*>(pair.m_pProxy1->m_clientObject);
  const btConvexHullShape* hull_a = HullOf(a);
  const btConvexHullShape* hull_b = HullOf(b);
  const bool far = (hull_b && !hull_a && !MayTouch(a, b, hull_b)) || (hull_a && !hull_b && !MayTouch(b, a, hull_a));
  if (far) {
    if (pair.m_algorithm) {
      btManifoldArray manifolds;
      pair.m_algorithm->getAllContactManifolds(manifolds);
      for (int i = 0; i < manifolds.size(); ++i) manifolds[i]->clearManifold();
    }
    return;
  }
  btCollisionDispatcher::defaultNearCallback(pair, dispatcher, info);
}

}  // namespace

void SetMeshHull(btCollisionObject* mesh_object, const btConvexHullShape* hull) {
  mesh_object->setUserPointer(const_cast<btConvexHullShape*>(hull));
  mesh_object->setUserIndex(kMeshHullTag);
}

void InstallHullCulledNearCallback(btCollisionDispatcher* dispatcher) {
  dispatcher->setNearCallback(&HullCulledNearCallback);
}

}  // namespace capsim::sim
