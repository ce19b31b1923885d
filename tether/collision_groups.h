#pragma once
// The collision filter groups of the one Bullet collision world (bit masks: two objects pair in
// its broadphase when each one's group is in the other's mask).
//   kGroupStatic      the floor and the barriers;
//   kGroupTether      tether links with Bullet's contact rows (the comparison spring modes);
//   kGroupCapsule     the capsule's shell with Bullet's contact rows;
//   kGroupArm         the arm's links and the EPM (kinematic; their contacts are reported);
//   kGroupChain       the tether's and the capsule's bodies under the soft contacts: they pair with
//                     the static bodies, the arm and (self contacts) each other, and the soft
//                     contacts' own pass takes their pairs (tether/chain_colliders.h).
namespace capsim::tether {

constexpr int kGroupStatic = 1 << 6;
constexpr int kGroupTether = 1 << 7;
constexpr int kGroupCapsule = 1 << 8;
constexpr int kGroupArm = 1 << 9;
constexpr int kGroupChain = 1 << 10;

}  // namespace capsim::tether
