#pragma once
// The arm's links and the EPM as kinematic bodies of the Bullet collision world: each moving URDF
// link (every link but the base, which is mounted on the world) gets its <collision> geometry as a
// Bullet shape (a mesh as the convex hull of its vertices, boxes, cylinders and spheres as
// themselves; several as one compound), posed every step from the arm's forward kinematics. They
// take no part in the dynamics (no contact response: the servo is position-controlled and
// kinematic); Bullet's broadphase and narrowphase find their contacts with the floor, the barriers
// and whatever else has a collider, and Contacts() reads them from the dispatcher's manifolds.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "scene/urdf_chain_loader.h"
#include "tether/collision_groups.h"

class btCollisionObject;
class btCollisionShape;
class btCollisionWorld;

namespace capsim::sim {

using tether::kGroupArm;  // tether/collision_groups.h has them all

// One contact of an arm link with another body, as the collision detection of a step found it.
struct ArmContact {
  std::string link;   // the URDF link
  const btCollisionObject* other = nullptr;  // null: other_name names it
  std::string other_name;
  double depth = 0;   // m, > 0: penetration
};

class ArmColliders {
 public:
  // Shape margin: Bullet's convex hulls are the hull grown by it, so contact is found this much
  // early. 0.1 mm (Bullet's default, 4 cm, would stop the arm 4 cm short), small beside the
  // faceting of a meshed cylinder (0.19 mm for the EPM's 36 facets) and large enough for GJK.
  static constexpr double kMargin = 1e-4;

  // Builds the shapes of `links` (those with <collision> geometry, the base excluded) and adds them
  // to `world` in `group`, colliding with `mask`. Throws InputError for a mesh that cannot be read.
  ArmColliders(const std::vector<UrdfLink>& links, btCollisionWorld* world, int group, int mask);
  ~ArmColliders();
  ArmColliders(const ArmColliders&) = delete;
  ArmColliders& operator=(const ArmColliders&) = delete;

  // Poses the colliders: X_WL of every link of `links` as given to the constructor (all of them,
  // in that order: CalcUrdfLinkPoses).
  void SetPoses(const std::vector<Eigen::Isometry3d>& X_WL);
  // The deepest contact of each (link, other body) pair that penetrates, from the world's manifolds
  // of the last collision detection.
  std::vector<ArmContact> Contacts() const;
  bool IsArm(const btCollisionObject* object) const;
  int IndexOf(const btCollisionObject* object) const;  // -1: not the arm's
  int size() const { return static_cast<int>(objects_.size()); }
  const btCollisionObject& object(int k) const { return *objects_[static_cast<std::size_t>(k)]; }
  const std::string& name(int k) const { return names_[static_cast<std::size_t>(k)]; }

 private:
  btCollisionWorld* world_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;  // every shape, children included
  std::vector<std::unique_ptr<btCollisionObject>> objects_;
  std::vector<int> link_index_;    // per object, into the constructor's links
  std::vector<std::string> names_;  // per object
};

}  // namespace capsim::sim
