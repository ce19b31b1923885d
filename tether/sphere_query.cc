// Sphere-against-obstacle queries through Bullet's dispatcher (see sphere_query.h).
#include "tether/sphere_query.h"

#include <algorithm>
#include <cmath>

#include <bullet/BulletCollision/BroadphaseCollision/btCollisionAlgorithm.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionObjectWrapper.h>
#include <bullet/BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <bullet/BulletCollision/CollisionDispatch/SphereTriangleDetector.h>
#include <bullet/BulletCollision/CollisionShapes/btBvhTriangleMeshShape.h>
#include <bullet/BulletCollision/CollisionShapes/btSphereShape.h>
#include <bullet/BulletCollision/CollisionShapes/btTriangleCallback.h>
#include <bullet/BulletCollision/CollisionShapes/btTriangleShape.h>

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

// A triangle mesh's triangles near the sphere, from its BVH, each through Bullet's sphere-triangle
// test (the one its dispatcher runs per triangle, without building an algorithm for each), in the
// mesh's frame M.
class TriangleCollector : public btTriangleCallback {
 public:
  TriangleCollector(const btVector3& centre_M, double radius, double max_gap, std::vector<SphereContact>* points)
      : centre_M_(centre_M), sphere_(radius), max_gap_(max_gap), points_(points) {}
  void processTriangle(btVector3* v, int /*part*/, int index) override {
    // a triangle whose plane lies beyond the sphere's reach cannot touch it (most of those the
    // BVH returns: it answers for boxes): skipped before Bullet's test builds its shapes
    const btVector3 n = (v[1] - v[0]).cross(v[2] - v[0]);
    const btScalar reach = sphere_.getRadius() + max_gap_;
    const btScalar height = n.dot(centre_M_ - v[0]);
    if (height * height > reach * reach * n.length2()) return;
    btTriangleShape triangle(v[0], v[1], v[2]);
    SphereTriangleDetector detector(&sphere_, &triangle, max_gap_);
    btVector3 point, normal;
    btScalar depth = 0, toi = 0;
    if (!detector.collide(centre_M_, point, normal, depth, toi, max_gap_)) return;
    SphereContact c;
    c.distance = depth;  // signed: distance - radius
    c.normal_W = ToEigen(normal);
    c.point_W = ToEigen(point);
    c.triangle = index;
    points_->push_back(c);
  }

 private:
  btVector3 centre_M_;
  btSphereShape sphere_;
  double max_gap_;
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
