#include "render/primitive_mesh.h"

#include <algorithm>
#include <cmath>

namespace capsim::render {
namespace {

constexpr double kPi = 3.14159265358979323846;

void AddVertex(TriangleMesh* mesh, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  for (int i = 0; i < 3; ++i) mesh->positions.push_back(static_cast<float>(p[i]));
  for (int i = 0; i < 3; ++i) mesh->normals.push_back(static_cast<float>(n[i]));
  mesh->bounds.extend(p);
}

void AddTriangle(TriangleMesh* mesh, const Eigen::Vector3d& a, const Eigen::Vector3d& na,
                 const Eigen::Vector3d& b, const Eigen::Vector3d& nb, const Eigen::Vector3d& c,
                 const Eigen::Vector3d& nc) {
  AddVertex(mesh, a, na);
  AddVertex(mesh, b, nb);
  AddVertex(mesh, c, nc);
}

// Quad a-b-c-d counter-clockwise seen from outside, as two triangles.
void AddQuad(TriangleMesh* mesh, const Eigen::Vector3d& a, const Eigen::Vector3d& na,
             const Eigen::Vector3d& b, const Eigen::Vector3d& nb, const Eigen::Vector3d& c,
             const Eigen::Vector3d& nc, const Eigen::Vector3d& d, const Eigen::Vector3d& nd) {
  AddTriangle(mesh, a, na, b, nb, c, nc);
  AddTriangle(mesh, a, na, c, nc, d, nd);
}

Eigen::Vector3d Radial(double angle) { return {std::cos(angle), std::sin(angle), 0.0}; }

// A surface of revolution about Gz through the profile points (r_k, z_k) with profile normals
// (nr_k, nz_k), listed from the bottom (z small) up; that order makes the quads counter-clockwise
// from outside.
struct ProfilePoint {
  double r, z, nr, nz;
};

void AddRevolution(TriangleMesh* mesh, const std::vector<ProfilePoint>& profile, int segments) {
  for (int s = 0; s < segments; ++s) {
    const double a0 = 2.0 * kPi * s / segments;
    const double a1 = 2.0 * kPi * (s + 1) / segments;
    const Eigen::Vector3d e0 = Radial(a0);
    const Eigen::Vector3d e1 = Radial(a1);
    for (std::size_t k = 0; k + 1 < profile.size(); ++k) {
      const ProfilePoint& lo = profile[k];
      const ProfilePoint& hi = profile[k + 1];
      const Eigen::Vector3d p00 = lo.r * e0 + lo.z * Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d p10 = lo.r * e1 + lo.z * Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d p11 = hi.r * e1 + hi.z * Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d p01 = hi.r * e0 + hi.z * Eigen::Vector3d::UnitZ();
      const Eigen::Vector3d n00 = (lo.nr * e0 + lo.nz * Eigen::Vector3d::UnitZ()).normalized();
      const Eigen::Vector3d n10 = (lo.nr * e1 + lo.nz * Eigen::Vector3d::UnitZ()).normalized();
      const Eigen::Vector3d n11 = (hi.nr * e1 + hi.nz * Eigen::Vector3d::UnitZ()).normalized();
      const Eigen::Vector3d n01 = (hi.nr * e0 + hi.nz * Eigen::Vector3d::UnitZ()).normalized();
      // degenerate quads at the poles collapse to one triangle
      if (lo.r == 0.0) {
        AddTriangle(mesh, p00, n00, p11, n11, p01, n01);
      } else if (hi.r == 0.0) {
        AddTriangle(mesh, p00, n00, p10, n10, p11, n11);
      } else {
        AddQuad(mesh, p00, n00, p10, n10, p11, n11, p01, n01);
      }
    }
  }
}

// A flat disc at height z facing +Gz (up) or -Gz.
void AddDisc(TriangleMesh* mesh, double radius, double z, bool up, int segments) {
  const Eigen::Vector3d n(0.0, 0.0, up ? 1.0 : -1.0);
  const Eigen::Vector3d centre(0, 0, z);
  for (int s = 0; s < segments; ++s) {
    const Eigen::Vector3d a = radius * Radial(2.0 * kPi * s / segments) + centre;
    const Eigen::Vector3d b = radius * Radial(2.0 * kPi * (s + 1) / segments) + centre;
    if (up) {
      AddTriangle(mesh, centre, n, a, n, b, n);
    } else {
      AddTriangle(mesh, centre, n, b, n, a, n);
    }
  }
}

// Hemisphere profile points from the equator (theta = 0) to the pole, shifted to z0; `sign` +1 for
// the upper cap, -1 for the lower. Returned bottom-up.
std::vector<ProfilePoint> HemisphereProfile(double radius, double z0, int sign, int rings) {
  std::vector<ProfilePoint> points;
  for (int k = 0; k <= rings; ++k) {
    const double theta = 0.5 * kPi * k / rings;
    const double r = (k == rings) ? 0.0 : radius * std::cos(theta);
    points.push_back(
        {r, z0 + sign * radius * std::sin(theta), std::cos(theta), sign * std::sin(theta)});
  }
  if (sign < 0) std::reverse(points.begin(), points.end());
  return points;
}

}  // namespace

TriangleMesh MakeBoxMesh(const Eigen::Vector3d& size) {
  TriangleMesh mesh;
  const Eigen::Vector3d h = 0.5 * size;
  // each face: outward axis n, and two in-plane axes u, v with u x v = n
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {1, -1}) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = sign;
      Eigen::Vector3d u = Eigen::Vector3d::Zero();
      u[(axis + 1) % 3] = 1.0;
      const Eigen::Vector3d v = n.cross(u);
      const Eigen::Vector3d c = n.cwiseProduct(h);
      const Eigen::Vector3d du = u.cwiseProduct(h);
      const Eigen::Vector3d dv = v.cwiseProduct(h);
      AddQuad(&mesh, c - du - dv, n, c + du - dv, n, c + du + dv, n, c - du + dv, n);
    }
  }
  return mesh;
}

TriangleMesh MakeSphereMesh(double radius, int segments, int rings) {
  return MakeCapsuleMesh(radius, 2.0 * radius, segments, rings);
}

TriangleMesh MakeCylinderMesh(double radius, double length, int segments) {
  TriangleMesh mesh;
  const double h = 0.5 * length;
  AddRevolution(&mesh, {{radius, -h, 1.0, 0.0}, {radius, h, 1.0, 0.0}}, segments);
  AddDisc(&mesh, radius, h, true, segments);
  AddDisc(&mesh, radius, -h, false, segments);
  return mesh;
}

TriangleMesh MakeCapsuleMesh(double radius, double length, int segments, int rings) {
  const double h = std::max(0.0, 0.5 * length - radius);  // half-length of the straight part
  std::vector<ProfilePoint> profile = HemisphereProfile(radius, -h, -1, rings);
  const std::vector<ProfilePoint> top = HemisphereProfile(radius, h, 1, rings);
  // the two equators coincide for a sphere (h = 0); the zero-height band between them is harmless
  profile.insert(profile.end(), top.begin(), top.end());
  TriangleMesh mesh;
  AddRevolution(&mesh, profile, segments);
  return mesh;
}

TriangleMesh MakeConeMesh(double radius, double height, int segments) {
  TriangleMesh mesh;
  // side normals tilt up by atan(radius / height)
  const double slant = std::hypot(radius, height);
  const double nr = height / slant;
  const double nz = radius / slant;
  AddRevolution(&mesh, {{radius, 0.0, nr, nz}, {0.0, height, nr, nz}}, segments);
  AddDisc(&mesh, radius, 0.0, false, segments);
  return mesh;
}

}  // namespace capsim::render
