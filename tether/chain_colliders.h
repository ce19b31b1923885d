#pragma once
// The tether's and the capsule's bodies as collision objects of the scene's one Bullet collision
// world, under the soft contacts: tether links as capsule shapes along their axis, the capsule's
// shell as a cylinder whose margin is its rims' rounding (or a capsule shape for a pill), in group
// kGroupChain (tether/collision_groups.h). Each step Update poses them and sets their bounds, and
// the world's broadphase pairs them:
//   - with static bodies: the obstacles each body may touch within the step, which the soft
//     contacts' narrowphase queries then test (tether/sphere_query.h);
//   - with each other (the self contacts, if on): Bullet's narrowphase gives each pair's closest
//     points; bodies next to each other in the chain (joined by a joint) are never paired;
//   - with the arm's colliders (guests): their penetrations are recorded (they push nothing).
// The world's own collision pass leaves these pairs alone (IsChainPair): their manifolds keep
// points up to Bullet's breaking threshold, not the relative one the world's own pairs use, and
// only this step's points.
#include <memory>
#include <vector>

#include <Eigen/Geometry>

class btCollisionObject;
class btCollisionWorld;
class btMultiBody;
struct btBroadphasePair;

namespace capsim::tether {

// One body of the chain: its multibody link (-1: the base) and its shape in its COM frame.
struct ChainBody {
  int link = 0;
  enum class Kind { kSegment, kRoundedCylinder } kind = Kind::kSegment;
  Eigen::Vector3d axis_B = Eigen::Vector3d::UnitX();  // unit; along it the segment or the cylinder
  double half_length = 0;  // m: kSegment, the axis segment's half length (the ends are rounded by
                           // radius beyond it); kRoundedCylinder, the shell's half length
  double radius = 0;       // m: kSegment, the tube's; kRoundedCylinder, the shell's
  double rounding = 0;     // m: kRoundedCylinder, the rims' rounding
};

struct SelfContactPoint {
  int a = 0, b = 0;           // body indices, a < b
  double distance = 0;        // m, signed: < 0 penetration
  Eigen::Vector3d normal_W;   // from b toward a (unit)
  Eigen::Vector3d point_a_W;  // on a's surface
  Eigen::Vector3d point_b_W;  // on b's surface
};

class ChainColliders {
 public:
  // bodies in chain order (neighbours in the list are joined and never paired); self_pairs: the
  // bodies pair with each other.
  ChainColliders(std::vector<ChainBody> bodies, bool self_pairs);
  ~ChainColliders();  // removes the objects from the world
  ChainColliders(const ChainColliders&) = delete;
  ChainColliders& operator=(const ChainColliders&) = delete;

  // Adds the bodies to `world` at their poses in `body` (cached by forwardKinematics; added at
  // one pose, N bodies would make N^2 pairs), pairing with the groups of `others` (kGroupStatic,
  // kGroupArm) and, with self_pairs, kGroupChain. Once, before Update; the world must outlive this.
  // If the world's dispatcher has Bullet's default near callback, it gets one that leaves these
  // pairs alone (a near callback of one's own must do so too: IsChainPair).
  void AddToWorld(btCollisionWorld* world, int others, const btMultiBody& body);
  bool in_world() const;

  // At the body's current poses (cached by forwardKinematics): poses the objects, sets their
  // bounds grown by `grow` (m: what a body can travel within the step, and a margin), updates the
  // broadphase's pairs, and reads them: the static bodies near each body, the self contacts closer
  // than max_gap (m; one point per pair, its deepest, ordered by (a, b)) and the guests'
  // penetrations.
  void Update(const btMultiBody& body, double grow, double max_gap);

  // The static bodies whose bounds meet body i's after the last Update (in no particular order).
  const std::vector<const btCollisionObject*>& near_statics(int i) const { return near_statics_[static_cast<std::size_t>(i)]; }
  const std::vector<SelfContactPoint>& self_contacts() const { return self_contacts_; }
  struct GuestContact {
    const btCollisionObject* guest = nullptr;  // e.g. an arm link's collider
    int body = 0;       // the chain's body (index into bodies())
    double depth = 0;   // m, > 0
  };
  // The guests' penetrations, one per (guest, body) pair, ordered by body.
  const std::vector<GuestContact>& guest_contacts() const { return guest_contacts_; }
  const std::vector<ChainBody>& bodies() const { return bodies_; }
  bool self_pairs() const { return self_pairs_; }

 private:
  // Sets each object's transform from the body's cached link transforms.
  void Pose(const btMultiBody& body);
  // Bullet's narrowphase of one pair (one object or both ours), into self_contacts_ or
  // guest_contacts_.
  void Narrowphase(btBroadphasePair& pair, double max_gap);

  struct Bullet;
  std::vector<ChainBody> bodies_;
  bool self_pairs_;
  std::unique_ptr<Bullet> bt_;
  std::vector<std::vector<const btCollisionObject*>> near_statics_;  // per body
  std::vector<SelfContactPoint> self_contacts_;
  std::vector<GuestContact> guest_contacts_;
};

// Whether either object of a broadphase pair is a ChainColliders body (its pairs are Update's).
bool IsChainPair(const btBroadphasePair& pair);

}  // namespace capsim::tether
