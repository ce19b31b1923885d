// The tether touches itself and the capsule (SoftContacts::SetChainBodies: the chain's bodies
// in the Bullet world, tether/chain_colliders.h; here a world with a dbvt broadphase, the scenes'
// sweep and prune in tests/sim): a soft tether dropped as a leaning column piles up without two
// links passing through each other, and a tether fallen across the capsule rests on its shell.
// Each check also runs with the self contacts off, where it must fail: the drop and the drape do
// make the bodies meet.
#include <cmath>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "tests/tether/bare_world.h"
#include "tether/soft_contacts.h"
#include "tether/tether_builder.h"

namespace capsim::tether {
namespace {

constexpr double kG = 9.81;

ContactBox Floor() {
  ContactBox box;
  box.X_WB.translation() = Eigen::Vector3d(0, 0, -0.1);
  box.half_extents = Eigen::Vector3d(1, 1, 0.1);
  box.friction = 0.3;
  return box;
}

// Distance between segments [p0, p1] and [q0, q1] (closest points by clamped parameters).
double SegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                       const Eigen::Vector3d& q1) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r), c = d1.dot(r), b = d1.dot(d2);
  const double denom = a * e - b * b;
  double s = denom > 1e-18 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0) t = 0, s = std::clamp(-c / a, 0.0, 1.0);
  else if (t > 1) t = 1, s = std::clamp((b - c) / a, 0.0, 1.0);
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

struct Chain {
  testing::BareWorld bare{btVector3(0, 0, -kG)};
  std::unique_ptr<TetherBody> tether;
  TetherParams params;

  Chain(int links, const CapsuleBody* capsule, const Eigen::Isometry3d& X_WR, bool self_contacts) {
    params.links = links;
    params.length = 0.02 * links;
    params.diameter = 0.006;
    params.mass = 0.0007 * links;  // about 1200 kg/m^3 over the 6 mm section, as the scenes'
    params.bending_stiffness = 1e-4;
    params.torsional_stiffness = 6.7e-5;
    params.damping = 1e-5;
    params.friction = 0.3;
    TetherBuildOptions o;
    o.anchor_fixed = false;
    o.soft_contacts = true;
    o.self_contacts = self_contacts;
    o.soft_contact_obstacles = {BoxObstacle(Floor())};
    std::string error;
    tether = BuildTether(params, capsule, X_WR, o, &error);
    EXPECT_TRUE(tether) << error;
    EXPECT_TRUE(tether->AddToWorld(bare.world.get()));
  }
  bool Step(double h) {
    bare.Step(h);
    tether->RefreshKinematics();
    const btMultiBody* mb = tether->multibody();
    for (int i = 0; i < 6 + mb->getNumDofs(); ++i)
      if (!std::isfinite(mb->getVelocityVector()[i])) return false;
    return true;
  }
  // link k's axis, end to end
  std::pair<Eigen::Vector3d, Eigen::Vector3d> Axis(int k) const {
    const Eigen::Isometry3d X = tether->LinkPose(tether->TetherLinkIndex(k));
    const Eigen::Vector3d half = X.linear().col(0) * (0.5 * params.length / params.links);
    return {X.translation() - half, X.translation() + half};
  }
  // the smallest surface gap between two links that are not neighbours, m (< 0: overlap)
  double MinSelfGap() const {
    double gap = HUGE_VAL;
    for (int i = 0; i < params.links; ++i)
      for (int j = i + 2; j < params.links; ++j) {
        const auto [p0, p1] = Axis(i);
        const auto [q0, q1] = Axis(j);
        gap = std::min(gap, SegmentDistance(p0, p1, q0, q1) - params.diameter);
      }
    return gap;
  }
};

// A 40-link (0.8 m) tether standing as a column leaning 10 deg, dropped from 2 mm above the floor:
// it folds and piles up over 1.5 s. The gap between links that are not neighbours never falls
// below -0.5 mm: a contact pair's stiffness is 1000 N/m (1e5 N/m per metre of tether over a
// half-link's 10 mm), so the few links stacked on one weigh tens of mN and press it in by tens of
// um; the rest is what a 2-3 m/s fall closes in the step before its reaction (lagged one step)
// reaches the lower link (measured: 0.37 mm). Passing through, links overlap by their diameter
// (6 mm).
double WorstGapOfADroppedColumn(bool self_contacts) {
  Eigen::Isometry3d X_WR(Eigen::AngleAxisd(M_PI / 2 - 10 * M_PI / 180, Eigen::Vector3d::UnitY()));
  X_WR.translation() = Eigen::Vector3d(0, 0, 0.002 + 0.003) - X_WR.linear() * Eigen::Vector3d(0.8, 0, 0);
  Chain c(40, nullptr, X_WR, self_contacts);
  double worst = HUGE_VAL;
  for (int i = 0; i < 1500; ++i) {
    if (!c.Step(1e-3)) return NAN;
    worst = std::min(worst, c.MinSelfGap());
  }
  return worst;
}

// The pile's energy (kinetic, gravity, the joint springs' and the contacts' elastic energy) falls
// over the drop: the contacts are passive although each pair's reaction reaches its later body a
// step late. That lag holds a pair's impulse in transit between two steps, so a single step can
// show a rise (up to 1.5 mJ here; none without self contacts); over every window of 5 steps the
// energy falls: none may gain 1e-6 J (measured: the least fall is 0.15 uJ; the column starts with
// 0.11 J).
TEST(SelfContacts, ADroppedColumnLosesEnergyAsItPiles) {
  Eigen::Isometry3d X_WR(Eigen::AngleAxisd(M_PI / 2 - 10 * M_PI / 180, Eigen::Vector3d::UnitY()));
  X_WR.translation() = Eigen::Vector3d(0, 0, 0.002 + 0.003) - X_WR.linear() * Eigen::Vector3d(0.8, 0, 0);
  Chain c(40, nullptr, X_WR, true);
  auto energy = [&] {
    return c.tether->KineticEnergy() + c.tether->GravityEnergy(Eigen::Vector3d(0, 0, -kG)) + c.tether->ElasticEnergy() +
           c.tether->soft_contacts()->ElasticEnergy();
  };
  const double start = energy();
  double window_start = start, worst_rise = -HUGE_VAL;
  for (int i = 1; i <= 1500; ++i) {
    ASSERT_TRUE(c.Step(1e-3));
    if (i % 5 == 0) {
      const double e = energy();
      worst_rise = std::max(worst_rise, e - window_start);
      window_start = e;
    }
  }
  EXPECT_LT(worst_rise, 1e-6);
  EXPECT_LT(energy(), start - 0.05);  // most of the height is gone
}

TEST(SelfContacts, ADroppedColumnPilesUpWithoutLinksPassingThroughEachOther) {
  const double with = WorstGapOfADroppedColumn(true);
  EXPECT_GT(with, -0.5e-3) << "links overlapped by " << -with * 1e3 << " mm";
  const double without = WorstGapOfADroppedColumn(false);
  EXPECT_LT(without, -3e-3) << "the drop does not make the links meet: the check above proves nothing";
}

// The scenes' capsule (20 x 22 mm, rims rounded 2 mm) lying on the floor heading +x, its tether
// laid straight behind it, is spun about the vertical by a torque of 5 mN m (a magnet turning it)
// for 2 s: the tether, joined at its rear, is dragged round and winds about it. Its links (but the
// one joined to the capsule) keep their axes at least their radius less 0.5 mm from the shell:
// the torque pulls the tether round with up to 5e-3 N m / 10 mm = 0.5 N, which presses a pair of
// stiffness 1000 N/m in by 0.5 mm (measured: 0.38 mm; passing through, 6 mm).
double WorstShellGap(bool self_contacts, double* turns) {
  CapsuleBody capsule;
  capsule.radius = 0.010;
  capsule.length = 0.022;
  capsule.end_radius = 0.002;
  capsule.mass = 0.012;
  capsule.X_WC = Eigen::Isometry3d(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));
  capsule.X_WC.translation() = Eigen::Vector3d(0, 0, 0.010);
  Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();
  X_WR.translation() = Eigen::Vector3d(-0.011 - 0.4, 0, 0.010);
  Chain c(20, &capsule, X_WR, self_contacts);
  double worst = HUGE_VAL, yaw = 0, last = 0;
  for (int i = 0; i < 2000; ++i) {
    c.tether->multibody()->addLinkTorque(c.tether->capsule_link(), btVector3(0, 0, 5e-3));
    if (!c.Step(1e-3)) return NAN;
    ContactCylinder shell;
    shell.X_WB = c.tether->LinkPose(c.tether->capsule_link());
    shell.radius = capsule.radius;
    shell.half_length = 0.5 * capsule.length;
    shell.rounding = capsule.end_radius;
    const Eigen::Vector3d h = shell.X_WB.linear().col(2);
    const double now = std::atan2(h.y(), h.x());
    yaw += std::remainder(now - last, 2 * M_PI);
    last = now;
    for (int k = 0; k + 1 < c.params.links; ++k) {
      const auto [p0, p1] = c.Axis(k);
      for (int q = 0; q <= 10; ++q)
        worst = std::min(worst, DistanceSphereCylinder(shell, p0 + (p1 - p0) * (q / 10.0), 0.5 * c.params.diameter).distance);
    }
  }
  *turns = yaw / (2 * M_PI);
  return worst;
}

TEST(SelfContacts, ATetherWoundRoundTheCapsuleDoesNotPassThroughIt) {
  double turns = 0;
  const double with = WorstShellGap(true, &turns);
  EXPECT_GT(with, -0.5e-3) << "a link went " << -with * 1e3 << " mm into the shell";
  EXPECT_GT(std::abs(turns), 1.0);
  const double without = WorstShellGap(false, &turns);
  EXPECT_LT(without, -3e-3) << "the tether does not reach the capsule: the check above proves nothing";
}

}  // namespace
}  // namespace capsim::tether
