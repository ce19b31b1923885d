#include "render/mesh_cache.h"

#include <dirent.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "render/render_error.h"
#include "test_util.h"

namespace capsim::render {
namespace {

using ::testing::HasSubstr;
using ::testing::MatchesRegex;

// A unit cube 2 x 1 x 0.5 (mm-like numbers on purpose: units are the file's), quads as in most
// exporters, with no normals so assimp must generate them.
constexpr const char* kCubeObj = R"(# test cube
v 0 0 0
v 2 0 0
v 2 1 0
v 0 1 0
v 0 0 0.5
v 2 0 0.5
v 2 1 0.5
v 0 1 0.5
f 1 4 3 2
f 5 6 7 8
f 1 2 6 5
f 2 3 7 6
f 3 4 8 7
f 4 1 5 8
)";

std::string ErrorOf(const std::string& path) {
  try {
    LoadMeshFile(path);
  } catch (const RenderError& e) {
    return e.what();
  }
  return "";
}

TEST(MeshCache, LoadsObjQuadsAsTrianglesWithNormals) {
  const std::string dir = testing::MakeTempDir("mesh");
  const std::string path = dir + "/cube.obj";
  testing::WriteTextFile(path, kCubeObj);
  MeshCache cache;
  const TriangleMesh& mesh = cache.Get(path);
  EXPECT_EQ(mesh.triangle_count(), 12);
  EXPECT_TRUE(mesh.bounds.min().isApprox(Eigen::Vector3d::Zero()));
  EXPECT_TRUE(mesh.bounds.max().isApprox(Eigen::Vector3d(2, 1, 0.5)));
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const Eigen::Vector3d n(mesh.normals[3 * v], mesh.normals[3 * v + 1], mesh.normals[3 * v + 2]);
    EXPECT_NEAR(n.norm(), 1.0, 1e-5);
  }
  // cached: the same object, loaded once
  EXPECT_EQ(&cache.Get(path), &mesh);
  EXPECT_EQ(cache.size(), 1u);
}

TEST(MeshCache, RejectsMissingFileNamingIt) {
  EXPECT_THAT(ErrorOf("/nonexistent/arm_link.obj"),
              MatchesRegex("/nonexistent/arm_link.obj: cannot read mesh: no such file"));
}

TEST(MeshCache, RejectsUnreadableFileNamingIt) {
  const std::string dir = testing::MakeTempDir("mesh_bad");
  const std::string garbage = dir + "/garbage.stl";
  testing::WriteTextFile(garbage, "this is not a mesh \x01\x02\x03");
  EXPECT_THAT(ErrorOf(garbage), MatchesRegex(".*garbage.stl: cannot read mesh: .+"));
  const std::string empty = dir + "/empty.obj";
  testing::WriteTextFile(empty, "# no faces\nv 0 0 0\n");
  EXPECT_THAT(ErrorOf(empty), MatchesRegex(".*empty.obj: cannot read mesh: .+"));
  EXPECT_THAT(ErrorOf(dir), HasSubstr("not a regular file"));
  MeshCache cache;
  EXPECT_THROW(cache.Preload({garbage}), RenderError);
  EXPECT_EQ(cache.size(), 0u);
}

// The arm's visual meshes (urdf/meshes/*.obj, written by the URDF work) load when present.
TEST(MeshCache, LoadsTheProjectMeshes) {
  const std::string dir = std::string(CAPSIM_SOURCE_DIR) + "/urdf/meshes";
  DIR* d = opendir(dir.c_str());
  if (d == nullptr) GTEST_SKIP() << dir << " does not exist yet";
  std::vector<std::string> paths;
  while (dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() > 4 && name.substr(name.size() - 4) == ".obj")
      paths.push_back(dir + "/" + name);
  }
  closedir(d);
  if (paths.empty()) GTEST_SKIP() << "no .obj files in " << dir;
  MeshCache cache;
  for (const std::string& path : paths) {
    const TriangleMesh& mesh = cache.Get(path);
    EXPECT_GT(mesh.triangle_count(), 0) << path;
    EXPECT_TRUE(mesh.bounds.min().allFinite() && mesh.bounds.max().allFinite()) << path;
  }
}

}  // namespace
}  // namespace capsim::render
