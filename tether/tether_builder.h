#pragma once
// Builds the tether (N rigid links, elastic spherical joints from tether_params.h) ending in the
// capsule as one btMultiBody, with its colliders, and adds it to a btMultiBodyDynamicsWorld.
//
// Layout. The tether leaves the anchor frame along its +x, straight, length L. Tether link k
// (0..N-1) has its frame Kk at its centre (= COM), Kx along the tether. Joint j (0..N) sits at
// x_j = j l: j = 0 the clamp (only with a clamped root), j = N the tether-capsule joint at the
// capsule's rear point (its axis point -length/2 along Cz from the capsule centre C). At rest the
// capsule's heading Cz continues the tether's Kx (R_KC = Ry(+90 deg)); a capsule posed otherwise
// starts with that joint deflected.
//   clamped root: fixed base at the anchor (no mass), links 0..N-1 = tether links, link N = capsule.
//   free root:    floating base = tether link 0, links 0..N-2 = tether links 1..N-1, link N-1 = capsule.
//
// Collision (docs/physics.md): with Bullet's contact rows the tether and the capsule collide with
// static geometry only (explicit group and mask; never with each other or themselves); with the
// soft contacts also with each other (self_contacts). Tether links are capsule shapes
// of the tether radius (their margin is that radius, so no extra margin); the capsule is a capsule
// shape of the shell radius. Contacts are only turned into solver rows within contact_threshold.
// Every body: linear/angular damping 0, max coordinate velocity raised, never sleeps.
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <bullet/BulletDynamics/Featherstone/btMultiBody.h>
#include <bullet/BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <bullet/BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include "tether/joint_springs.h"
#include "tether/collision_groups.h"
#include "tether/soft_contacts.h"
#include "tether/tether_params.h"
#include "tether/tether_world.h"

namespace capsim::tether {

class TetherDynamicsWorld;

struct CapsuleBody {
  double radius = 0.010;   // shell radius, m
  double length = 0.022;   // shell length including the rounded ends, m
  // radius of the rounding of the shell's ends, m, in (0, radius]: radius gives hemispherical ends
  // (a pill); smaller, a cylinder with rounded rims that lies flat on a barrier along its length
  double end_radius = 0.010;
  double mass = 0.005;     // kg
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();  // principal moments about the COM in C, kg m^2; zero: solid capsule
  double friction = 0.3;   // Coulomb coefficient
  // rolling / spinning resistance, m: contact torque up to this length times the normal force
  double rolling_friction = 1e-5;  // scene/scene.h CapsuleSpec says why it is not 0
  double spinning_friction = 0;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();  // initial pose, C at the COM, Cz = heading
};

// Principal moments (I_xx, I_yy, I_zz) of a uniform solid capsule (cylinder + two hemispheres)
// along Cz about its centre, kg m^2.
Eigen::Vector3d SolidCapsuleInertia(double radius, double length, double mass);
// The same for a uniform solid cylinder of that radius and length (rim rounding neglected).
Eigen::Vector3d SolidCylinderInertia(double radius, double length, double mass);

struct TetherBuildOptions {
  SpringMode spring_mode = SpringMode::kImplicit;
  bool anchor_fixed = true;              // clamped root (true) or free root
  double max_coordinate_velocity = 1e3;  // rad/s, m/s (Bullet's default of 100 clamps silently)
  double contact_threshold = 1e-3;       // m: manifold points farther apart make no solver rows
  bool tether_collides = true;           // false: only the capsule touches static geometry
  // true: the tether links and the capsule touch soft_contact_obstacles through soft contacts solved
  // with the springs (tether/soft_contacts.h; needs SpringMode::kImplicit), not through Bullet's
  // contact rows: no Bullet colliders then.
  bool soft_contacts = false;
  std::vector<ContactObstacle> soft_contact_obstacles;  // static; found by the world's broadphase
  int friction_passes = 1;                 // soft contacts' solves per step (SoftContacts)
  // soft contacts: the tether touches itself (links that are not neighbours) and the capsule
  // (SoftContacts::SetChainBodies)
  bool self_contacts = true;
  // their coefficients (tether links with each other, the tether with the capsule); NaN: the
  // smaller of the two bodies'
  double tether_tether_friction = std::numeric_limits<double>::quiet_NaN();
  double tether_capsule_friction = std::numeric_limits<double>::quiet_NaN();
  double tether_contact_stiffness = 1e5;   // N/m per metre of tether
  double tether_contact_damping = 100;     // N s/m per metre of tether
  double capsule_contact_stiffness = 1e5;  // N/m per shell contact point
  double capsule_contact_damping = 10;     // N s/m per shell contact point
  double capsule_tolerance = 1e-3;       // m: allowed gap between the tether end and the capsule rear
};

class TetherBody {
 public:
  ~TetherBody();
  TetherBody(const TetherBody&) = delete;
  TetherBody& operator=(const TetherBody&) = delete;

  btMultiBody* multibody() const { return body_.get(); }
  JointSprings* springs() const { return springs_.get(); }
  const TetherDiscretization& discretization() const { return disc_; }
  int links() const { return disc_.links; }
  bool anchor_fixed() const { return anchor_fixed_; }
  bool has_capsule() const { return capsule_link_ >= 0; }
  int capsule_link() const { return capsule_link_; }  // multibody link index of the capsule, -1 if none
  // multibody link index of tether link k (0..N-1); -1 for the base (free root, k = 0).
  int TetherLinkIndex(int k) const { return anchor_fixed_ ? k : k - 1; }
  const btCollisionObject* capsule_collider() const;  // null with soft contacts
  // The soft contacts (null unless TetherBuildOptions::soft_contacts): shapes 0..N-1 the tether
  // links in order, shape N the capsule (if any).
  const SoftContacts* soft_contacts() const { return soft_contacts_.get(); }
  SoftContacts* soft_contacts() { return soft_contacts_.get(); }
  // Index of the capsule's shape in soft_contacts()->shapes(), -1 without soft contacts or capsule.
  int capsule_contact_shape() const { return capsule_contact_shape_; }

  // Recomputes the cached link poses (Bullet's step does not refresh m_cachedWorldTransform);
  // call after each step before LinkPose / GravityEnergy.
  void RefreshKinematics();
  // World pose of a multibody link's COM frame (-1: base), as of the last RefreshKinematics.
  Eigen::Isometry3d LinkPose(int multibody_link) const;
  // Its origin alone (cheaper: no rotation conversion).
  Eigen::Vector3d LinkPosition(int multibody_link) const;
  // Kinetic energy of every moving link, J.
  double KineticEnergy() const;
  // Gravity potential sum m g . p relative to z = 0 for gravity g, J (=-sum m g.p).
  double GravityEnergy(const Eigen::Vector3d& gravity) const;
  double ElasticEnergy() const { return springs_->ElasticEnergy(); }

  // Adds body, colliders and the springs (kImplicitRows: constraint rows; kImplicit: registered
  // with the world, which must then be a TetherDynamicsWorld, else false) to the world; removed in
  // the destructor.
  [[nodiscard]] bool AddToWorld(btMultiBodyDynamicsWorld* world);

 private:
  friend std::unique_ptr<TetherBody> BuildTether(const TetherParams&, const CapsuleBody*,
                                                 const Eigen::Isometry3d&,
                                                 const TetherBuildOptions&, std::string*);
  TetherBody() = default;

  TetherDiscretization disc_;
  bool anchor_fixed_ = true;
  int capsule_link_ = -1;
  double friction_ = 0.3;
  TetherBuildOptions options_;
  btMultiBodyDynamicsWorld* world_ = nullptr;
  TetherDynamicsWorld* tether_world_ = nullptr;  // world_, if it is one
  btAlignedObjectArray<btQuaternion> scratch_q_;  // forwardKinematics scratch (other worlds)
  btAlignedObjectArray<btVector3> scratch_m_;
  std::unique_ptr<btMultiBody> body_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders_;
  std::vector<int> collider_groups_;
  std::unique_ptr<JointSprings> springs_;
  std::unique_ptr<SoftContacts> soft_contacts_;
  int capsule_contact_shape_ = -1;
};

// X_WR: the anchor frame (tether root, tether along +x). capsule may be null (tether alone, e.g.
// beam tests: then joint N does not exist). Returns null and sets *error (one line naming the
// field) if params are invalid or the capsule rear is farther than capsule_tolerance from the
// tether end.
std::unique_ptr<TetherBody> BuildTether(const TetherParams& params, const CapsuleBody* capsule,
                                        const Eigen::Isometry3d& X_WR,
                                        const TetherBuildOptions& options, std::string* error);

}  // namespace capsim::tether
