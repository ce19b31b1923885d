#pragma once
// A triangle soup with per-vertex normals, in the mesh's own frame G and units (metres once the
// URDF scale is applied). Flat arrays laid out for glVertexPointer/glNormalPointer: vertex k is
// positions[3k .. 3k+2], triangle t is vertices 3t, 3t+1, 3t+2 (counter-clockwise seen from
// outside).
#include <Eigen/Geometry>
#include <vector>

namespace capsim::mesh {

struct TriangleMesh {
  std::vector<float> positions;  // p_GoV, m (or mesh-file units before scaling), xyz per vertex
  std::vector<float> normals;    // unit outward normals in G, xyz per vertex
  Eigen::AlignedBox3d bounds;    // axis-aligned bounds of the vertices in G

  int vertex_count() const { return static_cast<int>(positions.size() / 3); }
  int triangle_count() const { return vertex_count() / 3; }
};

}  // namespace capsim::mesh
