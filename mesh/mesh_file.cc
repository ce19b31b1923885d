#include "mesh/mesh_file.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <sys/stat.h>

#include <assimp/Importer.hpp>

#include "common/input_error.h"

namespace capsim::mesh {
namespace {

[[noreturn]] void Fail(const std::string& path, const std::string& reason) {
  throw InputError(path + ": cannot read mesh: " + reason);
}

void AppendMesh(const aiMesh& m, TriangleMesh* out) {
  for (unsigned f = 0; f < m.mNumFaces; ++f) {
    const aiFace& face = m.mFaces[f];
    // aiProcess_Triangulate leaves points and lines as 1- and 2-index faces; they have no surface
    if (face.mNumIndices != 3) continue;
    for (unsigned k = 0; k < 3; ++k) {
      const unsigned i = face.mIndices[k];
      const aiVector3D& p = m.mVertices[i];
      const aiVector3D& n = m.mNormals[i];
      out->positions.insert(out->positions.end(), {p.x, p.y, p.z});
      out->normals.insert(out->normals.end(), {n.x, n.y, n.z});
      out->bounds.extend(Eigen::Vector3d(p.x, p.y, p.z));
    }
  }
}

}  // namespace

TriangleMesh LoadMeshFile(const std::string& path) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) Fail(path, "no such file");
  if (!S_ISREG(st.st_mode)) Fail(path, "not a regular file");
  Assimp::Importer importer;
  // PreTransformVertices bakes node transforms in; GenSmoothNormals only fills missing normals.
  // Meshes of points/lines are dropped so every face left is a triangle.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_GenSmoothNormals | aiProcess_PreTransformVertices |
                aiProcess_SortByPType | aiProcess_JoinIdenticalVertices);
  if (scene == nullptr) Fail(path, importer.GetErrorString());
  TriangleMesh mesh;
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
    const aiMesh* m = scene->mMeshes[i];
    if (m->mNormals == nullptr) continue;  // GenSmoothNormals gives every triangle mesh normals
    AppendMesh(*m, &mesh);
  }
  if (mesh.triangle_count() == 0) Fail(path, "the file holds no triangles");
  return mesh;
}

}  // namespace capsim::mesh
