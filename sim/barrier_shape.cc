// Bullet shapes of the floor and barriers (see barrier_shape.h).
#include "sim/barrier_shape.h"

#include <algorithm>
#include <cstdio>
#include <vector>

#include <bullet/BulletCollision/CollisionShapes/btBoxShape.h>
#include <bullet/BulletCollision/CollisionShapes/btBvhTriangleMeshShape.h>
#include <bullet/BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <bullet/BulletCollision/CollisionShapes/btCylinderShape.h>
#include <bullet/BulletCollision/CollisionShapes/btSphereShape.h>
#include <bullet/BulletCollision/CollisionShapes/btStaticPlaneShape.h>
#include <bullet/BulletCollision/CollisionShapes/btTriangleMesh.h>

#include "common/input_error.h"
#include "mesh/mesh_file.h"
#include "scene/scene_yaml.h"
#include "tether/bullet_convert.h"

namespace capsim::sim {
namespace {

constexpr double kMinMeshExtent = 1e-3;  // m: smaller is a file in metres read as if in km, or a speck
constexpr double kMaxMeshExtent = 1e3;   // m: larger is a file in mm read as metres
constexpr double kHullMargin = 1e-5;     // m

std::string Num(double v) { return scene_yaml::FormatNumber(v); }
std::string Short(double v) {  // 4 significant digits: a mesh's float vertices carry noise beyond
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

// The file's vertices scaled to metres, checked for size.
std::vector<Eigen::Vector3d> MeshVertices(const BarrierSpec& spec, const std::string& where) {
  mesh::TriangleMesh m;
  try {
    m = mesh::LoadMeshFile(spec.mesh);
  } catch (const InputError& e) {
    throw InputError(where + ".mesh: " + e.what());
  }
  std::vector<Eigen::Vector3d> v(m.vertex_count());
  Eigen::AlignedBox3d bounds;
  for (int k = 0; k < m.vertex_count(); ++k) {
    v[k] = spec.mesh_scale * Eigen::Vector3d(m.positions[3 * k], m.positions[3 * k + 1], m.positions[3 * k + 2]);
    bounds.extend(v[k]);
  }
  const double extent = bounds.isEmpty() ? 0 : bounds.sizes().maxCoeff();
  if (!(extent >= kMinMeshExtent) || !(extent <= kMaxMeshExtent)) {
    throw InputError(where + ".mesh: " + spec.mesh + ": expected a mesh between " + Num(kMinMeshExtent) + " m and " +
                     Num(kMaxMeshExtent) + " m across after mesh_scale = " + Num(spec.mesh_scale) + ", got " +
                     Short(extent) + " m (a file in mm needs mesh_scale: 0.001)");
  }
  return v;
}

}  // namespace

BarrierShape::BarrierShape() = default;
BarrierShape::BarrierShape(BarrierShape&&) noexcept = default;
BarrierShape& BarrierShape::operator=(BarrierShape&&) noexcept = default;
BarrierShape::~BarrierShape() = default;

BarrierShape MakeBarrierShape(const BarrierSpec& spec, const std::string& where) {
  BarrierShape out;
  using Shape = BarrierSpec::Shape;
  switch (spec.shape) {
    case Shape::kBox: {
      auto box = std::make_unique<btBoxShape>(ToBullet(Eigen::Vector3d(0.5 * spec.size)));
      box->setMargin(std::min(1e-3, 0.25 * spec.size.minCoeff()));
      out.shape = std::move(box);
      break;
    }
    case Shape::kSphere:
      out.shape = std::make_unique<btSphereShape>(spec.radius);
      break;
    case Shape::kCylinder: {
      auto cylinder = std::make_unique<btCylinderShapeZ>(btVector3(spec.radius, spec.radius, 0.5 * spec.length));
      cylinder->setMargin(std::min(1e-3, 0.25 * std::min(spec.radius, 0.5 * spec.length)));
      out.shape = std::move(cylinder);
      break;
    }
    case Shape::kPlane:
      out.shape = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0);
      break;
    case Shape::kHull: {
      const std::vector<Eigen::Vector3d> points = spec.mesh.empty() ? spec.points : MeshVertices(spec, where);
      // the points must span a volume: the smallest spread of the centred points, against the largest
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const Eigen::Vector3d& p : points) mean += p;
      mean /= std::max<std::size_t>(1, points.size());
      Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
      for (const Eigen::Vector3d& p : points) spread += (p - mean) * (p - mean).transpose();
      const Eigen::Vector3d eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(spread).eigenvalues();
      if (points.size() < 4 || !(eig.minCoeff() > 1e-12 * eig.maxCoeff()) || !(eig.maxCoeff() > 0)) {
        throw InputError(where + (spec.mesh.empty() ? ".points" : ".mesh") +
                         ": expected points that span a volume (a hull of coplanar or collinear points is flat)");
      }
      auto hull = std::make_unique<btConvexHullShape>();
      for (const Eigen::Vector3d& p : points) hull->addPoint(ToBullet(p), false);
      hull->recalcLocalAabb();
      hull->optimizeConvexHull();
      hull->setMargin(kHullMargin);
      out.shape = std::move(hull);
      break;
    }
    case Shape::kMesh: {
      const std::vector<Eigen::Vector3d> v = MeshVertices(spec, where);
      auto triangles = std::make_unique<btTriangleMesh>(true, false);
      const double extent = [&] {
        Eigen::AlignedBox3d b;
        for (const Eigen::Vector3d& p : v) b.extend(p);
        return b.sizes().maxCoeff();
      }();
      int kept = 0;
      for (std::size_t t = 0; t + 2 < v.size(); t += 3) {
        // zero-area triangles (to 1e-12 of the mesh's extent squared) have no normal
        const Eigen::Vector3d normal = (v[t + 1] - v[t]).cross(v[t + 2] - v[t]);
        if (!(normal.norm() > 1e-12 * extent * extent)) continue;
        triangles->addTriangle(ToBullet(v[t]), ToBullet(v[t + 1]), ToBullet(v[t + 2]), false);
        out.triangle_normals_B.push_back(normal.normalized());
        ++kept;
      }
      if (kept == 0) throw InputError(where + ".mesh: " + spec.mesh + ": expected triangles with an area, every one is degenerate");
      auto shape = std::make_unique<btBvhTriangleMeshShape>(triangles.get(), true);
      shape->setMargin(0);
      out.shape = std::move(shape);
      out.triangles = std::move(triangles);
      out.triangle_count = kept;
      Eigen::AlignedBox3d box;
      for (const Eigen::Vector3d& p : v) box.extend(p);
      out.bound_box = std::make_unique<btBoxShape>(ToBullet(Eigen::Vector3d(0.5 * box.sizes())));
      out.bound_box->setMargin(0);
      out.bound = std::make_unique<MeshBound>();
      out.bound->box = out.bound_box.get();
      out.bound->X_MB = btTransform(btMatrix3x3::getIdentity(), ToBullet(Eigen::Vector3d(box.center())));
      break;
    }
  }
  return out;
}

}  // namespace capsim::sim
