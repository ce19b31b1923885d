#pragma once
// OBJ files written by tests: a box and a straight tube, their triangles wound counter-clockwise
// seen from the side they push toward (a box's outside, a tube's axis).
#include <cmath>
#include <fstream>
#include <string>

#include <Eigen/Geometry>

namespace capsim::sim::test_meshes {

// A box of full extents `size` centred on the file's origin.
inline void WriteBoxObj(const std::string& path, const Eigen::Vector3d& size) {
  std::ofstream f(path);
  for (int k = 0; k < 8; ++k)
    f << "v " << (k & 1 ? 0.5 : -0.5) * size.x() << " " << (k & 2 ? 0.5 : -0.5) * size.y() << " "
      << (k & 4 ? 0.5 : -0.5) * size.z() << "\n";
  // faces as corner quads, counter-clockwise seen from outside (OBJ indices from 1)
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : faces) {
    f << "f " << q[0] + 1 << " " << q[1] + 1 << " " << q[2] + 1 << "\n";
    f << "f " << q[0] + 1 << " " << q[2] + 1 << " " << q[3] + 1 << "\n";
  }
}

// A tube along the file's x from x0 to x1, of inner radius r (its vertices on that circle),
// `sides` facets round, rings `step` apart. The facets face the axis; one facet is centred at the
// bottom (-z) and one at the top, so that a body resting on either touches a flat face at the
// apothem r cos(pi / sides) from the axis.
inline void WriteTubeObj(const std::string& path, double x0, double x1, double r, int sides, double step) {
  std::ofstream f(path);
  const int rings = std::max(2, static_cast<int>(std::ceil((x1 - x0) / step)) + 1);
  for (int i = 0; i < rings; ++i) {
    const double x = x0 + (x1 - x0) * i / (rings - 1);
    for (int k = 0; k < sides; ++k) {
      const double a = -M_PI / 2 + M_PI / sides + 2 * M_PI * k / sides;
      f << "v " << x << " " << r * std::cos(a) << " " << r * std::sin(a) << "\n";
    }
  }
  auto id = [&](int i, int k) { return i * sides + (k % sides) + 1; };
  for (int i = 0; i + 1 < rings; ++i) {
    for (int k = 0; k < sides; ++k) {
      // seen from the axis, (i, k) -> (i, k + 1) -> (i + 1, k + 1) turns counter-clockwise
      f << "f " << id(i, k) << " " << id(i + 1, k + 1) << " " << id(i, k + 1) << "\n";
      f << "f " << id(i, k) << " " << id(i + 1, k) << " " << id(i + 1, k + 1) << "\n";
    }
  }
}

}  // namespace capsim::sim::test_meshes
