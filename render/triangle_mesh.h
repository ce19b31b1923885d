#pragma once
// The renderer draws the mesh library's triangle soups (mesh/triangle_mesh.h).
#include "mesh/triangle_mesh.h"

namespace capsim::render {

using mesh::TriangleMesh;

}  // namespace capsim::render
