#pragma once
// Loads the URDF's visual meshes (OBJ, STL, DAE, ... whatever assimp reads) once each and keeps
// them as triangle soups. The mesh id is the file path as given; nodes' transforms are baked in, so
// a mesh's vertices are in its file's root frame and units (the URDF <mesh scale> is applied by the
// renderer, never guessed here).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mesh/mesh_file.h"
#include "render/triangle_mesh.h"

namespace capsim::render {

class MeshCache {
 public:
  // The mesh at `path`, loading it on first use. Throws RenderError
  // "<path>: cannot read mesh: <reason>" if the file is missing, assimp cannot parse it, or it
  // holds no triangles. The reference stays valid for the cache's lifetime.
  const TriangleMesh& Get(const std::string& path);
  // Get() for each path, so a run can fail on a bad mesh before it starts.
  void Preload(const std::vector<std::string>& paths);

  std::size_t size() const { return meshes_.size(); }

 private:
  std::map<std::string, std::unique_ptr<TriangleMesh>> meshes_;
};

// Reads one mesh file through assimp (no caching), as MeshCache::Get.
using mesh::LoadMeshFile;

}  // namespace capsim::render
