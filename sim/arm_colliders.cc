#include "sim/arm_colliders.h"

#include <algorithm>
#include <map>

#include <bullet/BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <bullet/BulletCollision/CollisionDispatch/btCollisionWorld.h>
#include <bullet/BulletCollision/CollisionShapes/btBoxShape.h>
#include <bullet/BulletCollision/CollisionShapes/btCompoundShape.h>
#include <bullet/BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <bullet/BulletCollision/CollisionShapes/btCylinderShape.h>
#include <bullet/BulletCollision/CollisionShapes/btSphereShape.h>

#include "mesh/mesh_file.h"
#include "tether/bullet_convert.h"

namespace capsim::sim {
namespace {

// The shape of one <collision> geometry in its own frame G (metres).
std::unique_ptr<btCollisionShape> GeometryShape(const UrdfGeometry& g) {
  std::unique_ptr<btCollisionShape> shape;
  switch (g.kind) {
    case UrdfGeometry::Kind::kMesh: {
      const mesh::TriangleMesh m = mesh::LoadMeshFile(g.mesh);
      auto hull = std::make_unique<btConvexHullShape>();
      for (int v = 0; v < m.vertex_count(); ++v) {
        hull->addPoint(btVector3(m.positions[3 * v] * g.scale.x(), m.positions[3 * v + 1] * g.scale.y(),
                                 m.positions[3 * v + 2] * g.scale.z()),
                       false);
      }
      hull->recalcLocalAabb();
      hull->optimizeConvexHull();  // the hull's vertices only: GJK's support function walks fewer
      shape = std::move(hull);
      break;
    }
    case UrdfGeometry::Kind::kBox:
      shape = std::make_unique<btBoxShape>(ToBullet(Eigen::Vector3d(0.5 * g.size)));
      break;
    case UrdfGeometry::Kind::kCylinder:
      shape = std::make_unique<btCylinderShapeZ>(btVector3(g.radius, g.radius, 0.5 * g.length));
      break;
    case UrdfGeometry::Kind::kSphere:
      shape = std::make_unique<btSphereShape>(g.radius);
      break;
  }
  shape->setMargin(ArmColliders::kMargin);
  return shape;
}

}  // namespace

ArmColliders::ArmColliders(const std::vector<UrdfLink>& links, btCollisionWorld* world, int group,
                           int mask)
    : world_(world) {
  for (std::size_t i = 0; i < links.size(); ++i) {
    const UrdfLink& link = links[i];
    const bool base = link.mount == UrdfLink::Mount::kBody && link.body < 0;
    if (base || link.collisions.empty()) continue;
    auto compound = std::make_unique<btCompoundShape>();
    for (const UrdfGeometry& g : link.collisions) {
      shapes_.push_back(GeometryShape(g));
      compound->addChildShape(ToBullet(g.X_LG), shapes_.back().get());
    }
    auto object = std::make_unique<btCollisionObject>();
    object->setCollisionShape(compound.get());
    object->setCollisionFlags(object->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT |
                              btCollisionObject::CF_NO_CONTACT_RESPONSE);
    object->setActivationState(DISABLE_DEACTIVATION);
    shapes_.push_back(std::move(compound));
    world_->addCollisionObject(object.get(), group, mask);
    objects_.push_back(std::move(object));
    link_index_.push_back(static_cast<int>(i));
    names_.push_back(link.name);
  }
}

ArmColliders::~ArmColliders() {
  for (auto& object : objects_) world_->removeCollisionObject(object.get());
}

void ArmColliders::SetPoses(const std::vector<Eigen::Isometry3d>& X_WL) {
  for (std::size_t k = 0; k < objects_.size(); ++k) {
    objects_[k]->setWorldTransform(ToBullet(X_WL[static_cast<std::size_t>(link_index_[k])]));
  }
}

bool ArmColliders::IsArm(const btCollisionObject* object) const { return IndexOf(object) >= 0; }

int ArmColliders::IndexOf(const btCollisionObject* object) const {
  for (std::size_t k = 0; k < objects_.size(); ++k)
    if (objects_[k].get() == object) return static_cast<int>(k);
  return -1;
}

std::vector<ArmContact> ArmColliders::Contacts() const {
  std::map<std::pair<std::size_t, const btCollisionObject*>, double> deepest;
  btDispatcher* dispatcher = world_->getDispatcher();
  for (int m = 0; m < dispatcher->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    const btCollisionObject* a = manifold->getBody0();
    const btCollisionObject* b = manifold->getBody1();
    for (std::size_t k = 0; k < objects_.size(); ++k) {
      const btCollisionObject* self = objects_[k].get();
      if (a != self && b != self) continue;
      const btCollisionObject* other = a == self ? b : a;
      for (int p = 0; p < manifold->getNumContacts(); ++p) {
        const double depth = -manifold->getContactPoint(p).getDistance();
        if (depth <= 0) continue;
        double& d = deepest[{k, other}];
        d = std::max(d, depth);
      }
    }
  }
  std::vector<ArmContact> out;
  for (const auto& [key, depth] : deepest) out.push_back({names_[key.first], key.second, "", depth});
  return out;
}

}  // namespace capsim::sim
