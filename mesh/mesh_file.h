#pragma once
// Reads a mesh file (OBJ, STL, PLY, DAE, ... whatever assimp reads) as one triangle soup: the
// nodes' transforms are baked in, so the vertices are in the file's root frame and units (a URDF
// <mesh scale> or a scene's scale is applied by the caller, never guessed here).
#include <string>

#include "mesh/triangle_mesh.h"

namespace capsim::mesh {

// Throws InputError "<path>: cannot read mesh: <reason>" if the file is missing, assimp cannot
// parse it, or it holds no triangles.
TriangleMesh LoadMeshFile(const std::string& path);

}  // namespace capsim::mesh
