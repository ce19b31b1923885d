#pragma once
// Tessellated primitives so scenes render without mesh files: the capsule, the tether links, the
// barriers and floor (boxes), and the arrow of an overlay (cylinder + cone). Each is centred on Go
// with its axis along Gz, like render::Geometry. `segments` is the number of facets around the axis
// (>= 3) and `rings` the number of latitude bands per hemisphere (>= 1); callers pass validated
// sizes.
#include "render/triangle_mesh.h"

namespace capsim::render {

// Full extents along Gx, Gy, Gz, m. Flat-shaded faces.
TriangleMesh MakeBoxMesh(const Eigen::Vector3d& size);
// Radius m; 2 * rings latitude bands.
TriangleMesh MakeSphereMesh(double radius, int segments, int rings);
// Radius and full length along Gz, m; smooth sides and flat caps.
TriangleMesh MakeCylinderMesh(double radius, double length, int segments);
// Radius and total length including both hemispherical ends (>= 2 radius), m.
TriangleMesh MakeCapsuleMesh(double radius, double length, int segments, int rings);
// Base disc of `radius` at z = 0, apex at z = `height`, m.
TriangleMesh MakeConeMesh(double radius, double height, int segments);

}  // namespace capsim::render
