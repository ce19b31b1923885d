// Sphere-against-obstacle queries through Bullet's dispatcher (see sphere_query.h).
#include "tether/sphere_query.h"

#include <algorithm>
#include <cmath>

#include <bullet/BulletCollision/BroadphaseCollision/btCollisionAlgorithm.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionObjectWrapper.h>
#include <bullet/BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <bullet/BulletCollision/CollisionShapes/btBvhTriangleMeshShape.h>
#include <bullet/BulletCollision/CollisionShapes/btSphereShape.h>
#include <bullet/BulletCollision/CollisionShapes/btTriangleCallback.h>

#include "tether/bullet_convert.h"

namespace capsim::tether {
namespace {

// Collects every point an algorithm reports (the sphere is body 0, the obstacle body 1: the
// normal points from the obstacle to the sphere, the point is on the obstacle), instead of adding
// it to a persistent manifold.
class PointCollector : public btManifoldResult {
 public:
  PointCollector(const btCollisionObjectWrapper* sphere, const btCollisionObjectWrapper* obstacle,
                 std::vector<SphereContact>* points)
      : btManifoldResult(sphere, obstacle), points_(points) {}
  void addContactPoint(const btVector3& normal_W, const btVector3& point_W, btScalar depth) override {
    SphereContact c;
    c.distance = depth;
    c.normal_W = ToEigen(normal_W);
    c.point_W = ToEigen(point_W);
    c.triangle = m_index1;
    points_->push_back(c);
  }

 private:
  std::vector<SphereContact>* points_;
};

constexpr double kMergeCosine = 0.70710678118654752;  // cos 45 deg

// The point of triangle (a, b, c) nearest to p: Voronoi regions of its vertices, edges and face
// (Ericson, Real-Time Collision Detection, 5.1.5), in the barycentric form that needs no square
// roots.
btVector3 ClosestPointOnTriangle(const btVector3& p, const btVector3& a, const btVector3& b, const btVector3& c) {
  const btVector3 ab = b - a, ac = c - a, ap = p - a;
  const btScalar d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const btVector3 bp = p - b;
  const btScalar d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const btScalar vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const btVector3 cp = p - c;
  const btScalar d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const btScalar vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const btScalar va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const btScalar denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// A triangle mesh's triangles near the sphere, from its BVH (Bullet's midphase), each tested by
// its nearest point to the sphere's centre, in the mesh's frame M. This is what Bullet's
// sphere-triangle test (SphereTriangleDetector) computes, without building a triangle shape and
// a detector per triangle: a third of a colon step went there. Equal to Bullet's convex-concave
// algorithm to 1e-12 m (SphereQuery.MeshQueryEqualsBulletsConvexConcaveAlgorithm).
class TriangleCollector : public btTriangleCallback {
 public:
  TriangleCollector(const btVector3& centre_M, double radius, double max_gap, std::vector<SphereContact>* points)
      : centre_M_(centre_M), radius_(radius), reach_(radius + max_gap), points_(points) {}
  void processTriangle(btVector3* v, int /*part*/, int index) override {
    const btVector3 q = ClosestPointOnTriangle(centre_M_, v[0], v[1], v[2]);
    const btVector3 d = centre_M_ - q;
    const btScalar d2 = d.length2();
    if (!(d2 <= reach_ * reach_)) return;
    SphereContact c;
    const btScalar dist = btSqrt(d2);
    btVector3 n;
    if (dist > SIMD_EPSILON) {
      n = d / dist;
    } else {  // the centre on the triangle: its face normal (as Bullet's test)
      n = (v[1] - v[0]).cross(v[2] - v[0]);
      n.normalize();
    }
    c.distance = dist - radius_;
    c.normal_W = ToEigen(n);
    c.point_W = ToEigen(q);
    c.triangle = index;
    points_->push_back(c);
  }

 private:
  btVector3 centre_M_;
  double radius_, reach_;
  std::vector<SphereContact>* points_;
};

// Any other shape: the algorithm Bullet's dispatcher picks, with the sphere grown by the gap.
void Dispatch(btCollisionDispatcher* dispatcher, const btDispatcherInfo& info, const btCollisionObject& obstacle,
              const Eigen::Vector3d& centre_W, double radius, double gap, std::vector<SphereContact>* raw) {
  const double grown = radius + gap;
  btSphereShape sphere(grown);
  btCollisionObject probe;
  probe.setCollisionShape(&sphere);
  btTransform T = btTransform::getIdentity();
  T.setOrigin(ToBullet(centre_W));
  probe.setWorldTransform(T);
  btCollisionObjectWrapper a(nullptr, &sphere, &probe, T, -1, -1);
  btCollisionObjectWrapper b(nullptr, obstacle.getCollisionShape(), &obstacle, obstacle.getWorldTransform(), -1, -1);
  btCollisionAlgorithm* algorithm = dispatcher->findAlgorithm(&a, &b, nullptr, BT_CLOSEST_POINT_ALGORITHMS);
  if (!algorithm) return;
  PointCollector collector(&a, &b, raw);
  algorithm->processCollision(&a, &b, info, &collector);
  algorithm->~btCollisionAlgorithm();
  dispatcher->freeCollisionAlgorithm(algorithm);
  for (SphereContact& c : *raw) {
    c.distance += gap;
    const double n = c.normal_W.norm();
    if (n > 0) c.normal_W /= n;
  }
}

}  // namespace

void QuerySphere(btCollisionDispatcher* dispatcher, const btDispatcherInfo& info,
                 const btCollisionObject& obstacle, const Eigen::Vector3d& centre_W, double radius,
                 double max_gap, int max_points, std::vector<SphereContact>* out,
                 const std::vector<Eigen::Vector3d>* triangle_normals_W) {
  thread_local std::vector<SphereContact> raw;
  raw.clear();
  const double gap = std::max(0.0, max_gap);
  if (obstacle.getCollisionShape()->getShapeType() == TRIANGLE_MESH_SHAPE_PROXYTYPE) {
    const auto* mesh = static_cast<const btBvhTriangleMeshShape*>(obstacle.getCollisionShape());
    const btTransform& X_WM = obstacle.getWorldTransform();
    const btVector3 centre_M = X_WM.invXform(ToBullet(centre_W));
    TriangleCollector collect(centre_M, radius, gap, &raw);
    const btVector3 reach(radius + gap, radius + gap, radius + gap);
    mesh->processAllTriangles(&collect, centre_M - reach, centre_M + reach);
    for (SphereContact& c : raw) {
      c.normal_W = ToEigen(X_WM.getBasis() * ToBullet(c.normal_W));
      c.point_W = ToEigen(X_WM * ToBullet(c.point_W));
    }
  } else {
    Dispatch(dispatcher, info, obstacle, centre_W, radius, gap, &raw);
  }
  // deepest first; ties by triangle index, so that the order does not depend on the BVH's
  std::sort(raw.begin(), raw.end(), [](const SphereContact& x, const SphereContact& y) {
    return x.distance != y.distance ? x.distance < y.distance : x.triangle < y.triangle;
  });
  const std::size_t first = out->size();
  for (const SphereContact& c : raw) {
    if (!(c.distance <= max_gap) || !c.normal_W.allFinite()) continue;
    if (triangle_normals_W && c.triangle >= 0 && c.triangle < static_cast<int>(triangle_normals_W->size()) &&
        !(c.normal_W.dot((*triangle_normals_W)[c.triangle]) > 0))
      continue;  // the back of a one-sided triangle
    // after the deepest, a point on or behind the tangent plane of a kept one is that contact
    // seen from another triangle: a sphere pressed into one face also reaches the edges of the
    // triangles around it (their nearest points lie on those edges, in the face's plane, with
    // normals tilted along the surface). A second wall (a corner, a bend's far side) lies in
    // front of it. Points whose normals are within 45 deg of a kept one's are the same contact.
    bool merged = false;
    for (std::size_t k = first; k < out->size(); ++k) {
      const SphereContact& kept = (*out)[k];
      merged = merged || kept.normal_W.dot(c.normal_W) > kMergeCosine ||
               (c.point_W - kept.point_W).dot(kept.normal_W) <= 1e-3 * radius;
    }
    if (merged) continue;
    out->push_back(c);
    if (static_cast<int>(out->size() - first) >= max_points) break;
  }
}

}  // namespace capsim::tether
