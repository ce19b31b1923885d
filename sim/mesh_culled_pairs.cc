// The hull test before Bullet's mesh narrowphase (see mesh_culled_pairs.h).
#include "sim/mesh_culled_pairs.h"

#include <bullet/BulletCollision/BroadphaseCollision/btCollisionAlgorithm.h>
#include <bullet/BulletCollision/BroadphaseCollision/btOverlappingPairCache.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <bullet/BulletCollision/CollisionShapes/btCompoundShape.h>
#include <bullet/BulletCollision/CollisionShapes/btBoxShape.h>
#include <bullet/BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <bullet/BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <bullet/BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>
#include <bullet/BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <bullet/BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include "tether/chain_colliders.h"

namespace capsim::sim {
namespace {

// A tag on the user index: the user pointer is a MeshBound (no other use of either here).
constexpr int kMeshBoundTag = 0x4d424e44;  // "MBND"

const MeshBound* BoundOf(const btCollisionObject* o) {
  return o->getUserIndex() == kMeshBoundTag ? static_cast<const MeshBound*>(o->getUserPointer()) : nullptr;
}

// Whether the convex shape at X may come within `reach` of the box at X_hull (GJK distance,
// margins included; a penetration counts as near).
bool Near(const btConvexShape* shape, const btTransform& X, const btBoxShape* hull,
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

// Whether any part of `body` may come within reach of the mesh's bound.
bool MayTouch(const btCollisionObject* body, const btCollisionObject* mesh, const MeshBound* bound) {
  const btBoxShape* hull = bound->box;
  const btTransform X_hull = mesh->getWorldTransform() * bound->X_MB;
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
               hull, X_hull, kReach))
        return true;
    }
    return false;
  }
  if (!shape->isConvex()) return true;
  return Near(static_cast<const btConvexShape*>(shape), body->getWorldTransform(), hull, X_hull, kReach);
}

void MeshCulledNearCallback(btBroadphasePair& pair, btCollisionDispatcher& dispatcher, const btDispatcherInfo& info) {
  if (tether::IsChainPair(pair)) return;  // the soft contacts' pass takes these
  const auto* a = static_cast<const btCollisionObject*>(pair.m_pProxy0->m_clientObject);
  const auto* b = static_cast<const btCollisionObject*>(pair.m_pProxy1->m_clientObject);
  const MeshBound* hull_a = BoundOf(a);
  const MeshBound* hull_b = BoundOf(b);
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

void SetMeshBound(btCollisionObject* mesh_object, const MeshBound* bound) {
  mesh_object->setUserPointer(const_cast<MeshBound*>(bound));
  mesh_object->setUserIndex(kMeshBoundTag);
}

void InstallMeshCulledNearCallback(btCollisionDispatcher* dispatcher) {
  dispatcher->setNearCallback(&MeshCulledNearCallback);
}

}  // namespace capsim::sim
