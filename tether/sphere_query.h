#pragma once
// Where a sphere touches, or comes within a gap of, a static Bullet collision object of any shape
// (box, sphere, cylinder, plane, convex hull, triangle mesh), by Bullet's narrowphase:
// - a triangle mesh: its BVH gives the triangles near the sphere and each one's point nearest the
//   centre (the point Bullet's sphere-triangle test finds, without the dispatcher's per-triangle
//   algorithm and shape objects, which cost several times the test; tests/tether/sphere_query_test.cc
//   checks both agree);
// - any other shape: the algorithm Bullet's dispatcher picks for the pair (closed-form sphere-box
//   and sphere-sphere, GJK for the other convex shapes). Bullet reports a separated pair only
//   within its contact-breaking threshold (a fraction of the shapes' sizes), but every
//   penetrating one: the query grows the sphere by the gap asked for, so that every point within
//   it penetrates, and takes the gap back off the distance (for a sphere the normal and the point
//   on the obstacle do not change with its radius: GJK works on its centre with the radius as
//   margin).
#include <vector>

#include <Eigen/Geometry>

class btCollisionDispatcher;
class btCollisionObject;
struct btDispatcherInfo;

namespace capsim::tether {

struct SphereContact {
  double distance = 0;                          // m, signed: < 0 penetration
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();  // outward from the obstacle, toward the sphere
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();    // on the obstacle's surface
  int triangle = -1;                            // mesh: the triangle's index; else -1
};

// Appends to *out every point of `obstacle` within `max_gap` of the sphere, deepest first, merged
// so that points whose normals are within 45 deg of a deeper one's are dropped (a sphere on the
// shared edge of two triangles of a flat or gently curved mesh touches both at one place: one
// contact, not two; a sphere in the corner of two walls keeps both), or whose point lies on or
// behind a deeper one's tangent plane (a sphere pressed into one face reaches the edges of the
// triangles around it there), at most max_points.
// triangle_normals_W: a mesh's triangles' normals (by triangle index, from their counter-clockwise
// winding), which makes them one-sided: a triangle pushes only toward the side it faces (Bullet's
// sphere-triangle test is two-sided, and a sphere near an edge of a closed mesh would also be
// pushed by the back of the next face, away from the edge). Null: as Bullet reports them.
void QuerySphere(btCollisionDispatcher* dispatcher, const btDispatcherInfo& info,
                 const btCollisionObject& obstacle, const Eigen::Vector3d& centre_W, double radius,
                 double max_gap, int max_points, std::vector<SphereContact>* out,
                 const std::vector<Eigen::Vector3d>* triangle_normals_W = nullptr);

}  // namespace capsim::tether
