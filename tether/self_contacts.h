#pragma once
// Where the tether touches itself or the capsule: the bodies' shapes in a small Bullet collision
// world of their own (tether links as capsule shapes along their axis, the capsule's shell as a
// cylinder whose margin is its rims' rounding, or a capsule shape for a pill), posed every step;
// Bullet's broadphase pairs them and its narrowphase gives each pair's closest points. Bodies
// next to each other in the chain (joined by a joint) are never paired. The soft contacts
// (tether/soft_contacts.h) turn each pair's deepest point into a contact.
#include <memory>
#include <vector>

#include <Eigen/Geometry>

class btCollisionShape;
class btMultiBody;

namespace capsim::tether {

// One body of the chain: its multibody link (-1: the base) and its shape in its COM frame.
struct SelfContactBody {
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

class SelfContacts {
 public:
  // bodies in chain order (neighbours in the list are joined and never paired).
  explicit SelfContacts(std::vector<SelfContactBody> bodies);
  ~SelfContacts();
  SelfContacts(const SelfContacts&) = delete;
  SelfContacts& operator=(const SelfContacts&) = delete;

  // The pairs closer than max_gap at the body's current poses (cached by forwardKinematics), one
  // point each (its deepest), ordered by (a, b).
  void Find(const btMultiBody& body, double max_gap, std::vector<SelfContactPoint>* out);

  // Guests: bodies that are not the chain's (the arm's links and the EPM), posed by the caller,
  // whose penetrations of the chain's bodies Find records (they push nothing). The shape must
  // outlive this. Returns the guest's id, 0, 1, ...
  int AddGuest(const btCollisionShape* shape);
  void SetGuestPose(int guest, const Eigen::Isometry3d& X_WG);
  struct GuestContact {
    int guest = 0, body = 0;  // the guest and the chain's body (index into bodies())
    double depth = 0;         // m, > 0
  };
  // The guests' penetrations found by the last Find, one per (guest, body) pair.
  const std::vector<GuestContact>& guest_contacts() const { return guest_contacts_; }
  const std::vector<SelfContactBody>& bodies() const { return bodies_; }

 private:
  struct Bullet;
  std::vector<SelfContactBody> bodies_;
  std::unique_ptr<Bullet> bt_;
  std::vector<GuestContact> guest_contacts_;
};

}  // namespace capsim::tether
