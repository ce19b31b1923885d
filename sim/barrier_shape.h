#pragma once
// The Bullet collision shape of a floor or barrier (scene/scene.h BarrierSpec), in the barrier's
// frame B:
//   box       btBoxShape, margin min(1 mm, a quarter of the smallest extent) (Bullet keeps a box's
//             margin inside its extents: the edges are rounded by it, the faces are exact);
//   sphere    btSphereShape (its margin is its radius: exact);
//   cylinder  btCylinderShapeZ, margin as a box's (inside: rims rounded by it);
//   plane     btStaticPlaneShape, normal Bz through B's origin;
//   hull      btConvexHullShape of the points or of a mesh file's vertices, margin 10 um (Bullet
//             adds a hull's margin outside its points: the hull grows by that much);
//   mesh      btBvhTriangleMeshShape of the file's triangles (zero-area ones dropped), no margin.
// Mesh-file vertices are scaled by mesh_scale. Bad geometry is an InputError naming where the
// barrier came from and the field: a file that cannot be read or holds no triangles, a mesh
// whose extent is below 1 mm or above 1 km (a unit mistake: mesh_scale turns mm into m), a hull
// whose points span no volume.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "scene/scene.h"
#include "sim/mesh_culled_pairs.h"

class btCollisionShape;
class btBoxShape;
class btStridingMeshInterface;

namespace capsim::sim {

struct BarrierShape {
  std::unique_ptr<btCollisionShape> shape;
  std::unique_ptr<btStridingMeshInterface> triangles;  // a mesh's triangles (the shape refers to them)
  // a mesh's bounding box in its frame, which holds it: a body apart from the box is apart from
  // the mesh (sim/mesh_culled_pairs.h)
  std::unique_ptr<btBoxShape> bound_box;
  std::unique_ptr<MeshBound> bound;  // on the heap: objects keep its address
  int triangle_count = 0;                              // mesh: triangles kept
  // mesh: per triangle kept (Bullet's triangle index), its unit normal in B from its winding
  std::vector<Eigen::Vector3d> triangle_normals_B;
  BarrierShape();
  BarrierShape(BarrierShape&&) noexcept;
  BarrierShape& operator=(BarrierShape&&) noexcept;
  ~BarrierShape();
};

// where: "FILE: barriers[2]" (messages append ".mesh: ...").
BarrierShape MakeBarrierShape(const BarrierSpec& spec, const std::string& where);

}  // namespace capsim::sim
