#include "render/mesh_cache.h"

namespace capsim::render {

const TriangleMesh& MeshCache::Get(const std::string& path) {
  auto it = meshes_.find(path);
  if (it == meshes_.end()) {
    it = meshes_.emplace(path, std::make_unique<TriangleMesh>(LoadMeshFile(path))).first;
  }
  return *it->second;
}

void MeshCache::Preload(const std::vector<std::string>& paths) {
  for (const std::string& path : paths) Get(path);
}

}  // namespace capsim::render
