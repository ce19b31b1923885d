#include "render/primitive_mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace capsim::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Signed volume by the divergence theorem, sum over triangles of a . (b x c) / 6: positive only if
// every triangle winds counter-clockwise seen from outside.
double SignedVolume(const TriangleMesh& mesh) {
  double volume = 0.0;
  for (int t = 0; t < mesh.triangle_count(); ++t) {
    const float* p = &mesh.positions[9 * t];
    const Eigen::Vector3d a(p[0], p[1], p[2]);
    const Eigen::Vector3d b(p[3], p[4], p[5]);
    const Eigen::Vector3d c(p[6], p[7], p[8]);
    volume += a.dot(b.cross(c)) / 6.0;
  }
  return volume;
}

// Every normal is unit and points away from the axis point nearest its vertex (or from the centre
// for boxes): outward for these convex shapes.
void ExpectUnitOutwardNormals(const TriangleMesh& mesh, double half_straight) {
  ASSERT_EQ(mesh.positions.size(), mesh.normals.size());
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    const Eigen::Vector3d p(mesh.positions[3 * v], mesh.positions[3 * v + 1],
                            mesh.positions[3 * v + 2]);
    const Eigen::Vector3d n(mesh.normals[3 * v], mesh.normals[3 * v + 1], mesh.normals[3 * v + 2]);
    EXPECT_NEAR(n.norm(), 1.0, 1e-6);  // float storage: ~1e-7 relative
    const Eigen::Vector3d axis_point(0, 0, std::clamp(p.z(), -half_straight, half_straight));
    EXPECT_GE(n.dot(p - axis_point), -1e-7) << "vertex " << v;
  }
}

// float vertices (~6e-8 relative) summed over a few thousand triangles: 1e-5 relative is ample.
constexpr double kFloatVolumeTol = 1e-5;

TEST(PrimitiveMesh, BoxHasExactVolumeAndBounds) {
  const Eigen::Vector3d size(0.3, 0.2, 0.1);
  const TriangleMesh box = MakeBoxMesh(size);
  EXPECT_EQ(box.triangle_count(), 12);
  EXPECT_NEAR(SignedVolume(box), size.prod(), kFloatVolumeTol * size.prod());
  EXPECT_TRUE(box.bounds.min().isApprox(-0.5 * size, 1e-7));
  EXPECT_TRUE(box.bounds.max().isApprox(0.5 * size, 1e-7));
  for (int v = 0; v < box.vertex_count(); ++v) {
    const Eigen::Vector3d p(box.positions[3 * v], box.positions[3 * v + 1],
                            box.positions[3 * v + 2]);
    const Eigen::Vector3d n(box.normals[3 * v], box.normals[3 * v + 1], box.normals[3 * v + 2]);
    // a face normal is the axis whose coordinate sits on the face
    const int axis = static_cast<int>(std::abs(n.x()) > 0.5 ? 0 : (std::abs(n.y()) > 0.5 ? 1 : 2));
    EXPECT_NEAR(p[axis], 0.5 * size[axis] * n[axis], 1e-7);
  }
}

// The cylinder is a prism on the inscribed regular n-gon: area (n / 2) r^2 sin(2 pi / n) exactly.
TEST(PrimitiveMesh, CylinderIsTheInscribedPrism) {
  const double r = 0.02;
  const double length = 0.05;
  for (int n : {3, 8, 32}) {
    const TriangleMesh cylinder = MakeCylinderMesh(r, length, n);
    const double expected = 0.5 * n * r * r * std::sin(2.0 * kPi / n) * length;
    EXPECT_NEAR(SignedVolume(cylinder), expected, kFloatVolumeTol * expected) << n;
    ExpectUnitOutwardNormals(cylinder, 0.5 * length);
  }
}

// Finer tessellation converges to the analytic volume pi r^2 (L - 2r) + 4/3 pi r^3 from below
// (inscribed facets): the error shrinks roughly 4x per doubling and is < 1 % at 64 segments.
TEST(PrimitiveMesh, CapsuleVolumeConvergesFromBelow) {
  const double r = 0.01;
  const double length = 0.022;
  const double exact = kPi * r * r * (length - 2 * r) + 4.0 / 3.0 * kPi * r * r * r;
  double previous_error = 1.0;
  for (int n : {8, 16, 32, 64}) {
    const TriangleMesh capsule = MakeCapsuleMesh(r, length, n, n / 4);
    const double error = (exact - SignedVolume(capsule)) / exact;
    EXPECT_GT(error, 0.0) << n;
    EXPECT_LT(error, 0.5 * previous_error) << n;
    previous_error = error;
    ExpectUnitOutwardNormals(capsule, 0.5 * length - r);
    EXPECT_NEAR(capsule.bounds.max().z(), 0.5 * length, 1e-7);
    EXPECT_NEAR(capsule.bounds.min().z(), -0.5 * length, 1e-7);
  }
  EXPECT_LT(previous_error, 0.01);
}

TEST(PrimitiveMesh, SphereAndConeAreClosedAndOutward) {
  const TriangleMesh sphere = MakeSphereMesh(0.03, 48, 12);
  const double sphere_exact = 4.0 / 3.0 * kPi * 0.03 * 0.03 * 0.03;
  EXPECT_NEAR(SignedVolume(sphere), sphere_exact, 0.02 * sphere_exact);  // 48x24 facets: ~1 % low
  ExpectUnitOutwardNormals(sphere, 0.0);
  const TriangleMesh cone = MakeConeMesh(0.01, 0.03, 64);
  const double cone_exact = kPi * 0.01 * 0.01 * 0.03 / 3.0;
  EXPECT_NEAR(SignedVolume(cone), cone_exact, 0.01 * cone_exact);  // 64-gon base: 0.16 % low
  EXPECT_NEAR(cone.bounds.max().z(), 0.03, 1e-7);
}

}  // namespace
}  // namespace capsim::render
