// The drag scene (scenes/drag.yaml): the EPM, carried by the arm, drags the capsule along the
// barrier plate. What the physics must give, and why:
//  - the capsule follows: during the drag it moves with the EPM, lagging behind it until the
//    magnet's pull along the plate overcomes Coulomb friction (mu times the normal force
//    f_z - m g) plus the tether's sliding drag; the lag is bounded by the one the magnetic model
//    alone gives (capsule heading along the local field, as the statics test checks);
//  - it never penetrates the plate by more than 1 mm (the required bound);
//  - the result does not hinge on the step: halving it changes little (soft contacts: the scene's
//    2 ms against 1 ms; Bullet's rows: 1 ms against 0.5 ms).
// All of it for both contact models (physics.contact: soft, the scene's, and bullet's rows).
// Shortened for the test suite: 7 s (1 s settle + 6 s = 12 cm of the 20 cm drag); for Bullet's
// rows also 10 links of 60 mm instead of 30 of 20 mm (same tether) and 10 solver iterations.
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "magnetics/cylinder_field.h"
#include "magnetics/wrench.h"
#include "sim/run_open_loop.h"
#include "scene/scene_chain.h"
#include "scene/scene_loader.h"

namespace capsim::sim {
namespace {

// The soft contacts run the scene's tether (30 links of 20 mm); Bullet's rows, O(links^2), 10 links.
Scene DragScene(double dt, const std::string& contact, int links = 0) {
  std::vector<std::string> set = {"physics.solver_iterations=10", "run.duration=7",
                                  "physics.dt=" + std::to_string(dt), "physics.contact=" + contact};
  if (contact == "bullet") links = 10;
  if (links > 0) set.push_back("tether.links=" + std::to_string(links));
  return LoadScene(std::string(CAPSIM_SOURCE_DIR) + "/scenes/drag.yaml", set);
}

// Lag d (m) of the capsule magnet behind the EPM along +x at which the magnetic pull along x equals
// mu (f_z - m g) + drag, the capsule at the plate (its centre at the scene's start height) with its
// heading along the local field. Bisection on [0, 0.1 m] (the pull grows with d there).
double FrictionLimitedLag(const Scene& s, const Eigen::Isometry3d& X_WE, double drag) {
  magnetics::MagnetPair magnets;
  magnets.epm = s.epm;
  magnets.capsule = s.capsule.magnet;
  const double mu = std::min(s.capsule.friction, s.barriers[0].friction);  // min rule (world.h)
  const double weight = s.capsule.mass * -s.physics.gravity.z();
  auto excess = [&](double d) {
    const Eigen::Vector3d p_WC = X_WE.translation() + Eigen::Vector3d(-d, 0, 0) +
                                 Eigen::Vector3d(0, 0, s.capsule.initial.position.z() - X_WE.translation().z());
    const Eigen::Vector3d p = p_WC - X_WE.translation();
    const Eigen::Vector3d B_W = X_WE.linear() * magnetics::CalcCylinderField(s.epm, X_WE.inverse() * p_WC);
    const magnetics::Wrench w = magnetics::CalcWrench(s.magnetics.model, magnets, p,
                                                      X_WE.linear().col(2), B_W.normalized());
    return w.force.x() - (mu * (w.force.z() - weight) + drag);  // +x: toward the EPM ahead
  };
  double lo = 0, hi = 0.1;
  if (excess(hi) < 0) return hi;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (excess(mid) < 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct DragTrace {
  double max_penetration = 0;  // m
  double mean_lag = 0;         // m, EPM x minus capsule x over the steady part of the drag
  double capsule_travel = 0;   // m, capsule x at the end minus at the drag's start
  double epm_travel = 0;       // m
  double mean_pull = 0;        // N, magnetic force along x over the steady part
  double mean_normal = 0;      // N, magnetic force along z minus the capsule's weight, same window
  Eigen::Isometry3d X_WE_end = Eigen::Isometry3d::Identity();
  RunSummary summary;
};

DragTrace RunDrag(const Scene& scene) {
  ArmModel arm;
  arm.chain = LoadSceneChain(scene);
  DragTrace t;
  double x_cap_start = 0, x_epm_start = 0, lag_sum = 0;
  int lag_samples = 0;
  RunOptions o;
  o.after_step = [&](const World& w) -> std::string {
    t.max_penetration = std::max(t.max_penetration, w.MaxBarrierPenetration());
    const double x_cap = w.p_WCm().x(), x_epm = w.X_WE().translation().x();
    if (std::abs(w.time() - 1.0) < 0.5 * scene.physics.dt) x_cap_start = x_cap, x_epm_start = x_epm;
    // steady: 3 s into the drag (the capsule first pitches toward the field and takes up the lag)
    if (w.time() >= 4.0) {
      lag_sum += x_epm - x_cap, ++lag_samples;
      t.mean_pull += w.magnetic_wrench().force.x();
      t.mean_normal += w.magnetic_wrench().force.z() + scene.capsule.mass * scene.physics.gravity.z();
    }
    t.capsule_travel = x_cap - x_cap_start;
    t.epm_travel = x_epm - x_epm_start;
    t.X_WE_end = w.X_WE();
    return "";
  };
  t.summary = RunScene(scene, &arm, o);
  t.mean_lag = lag_samples ? lag_sum / lag_samples : 0;
  t.mean_pull /= std::max(lag_samples, 1);
  t.mean_normal /= std::max(lag_samples, 1);
  return t;
}

// The runs, once per contact model and step for the whole suite.
class PhysicsDrag : public ::testing::TestWithParam<std::string> {
 protected:
  static const DragTrace& Trace(const std::string& contact, double dt) {
    static std::map<std::pair<std::string, double>, DragTrace> runs;
    const auto key = std::make_pair(contact, dt);
    auto it = runs.find(key);
    if (it == runs.end()) it = runs.emplace(key, RunDrag(DragScene(dt, contact))).first;
    return it->second;
  }
  // the scene's 2 ms on the soft contacts; Bullet's rows at 1 ms (where they were measured)
  double coarse_dt() const { return GetParam() == "soft" ? 2e-3 : 1e-3; }
  const DragTrace& coarse() const { return Trace(GetParam(), coarse_dt()); }
  const DragTrace& fine() const { return Trace(GetParam(), 0.5 * coarse_dt()); }
};

// Follows, sliding at the friction limit. While it slides, the mean pull along the plate is
// Coulomb friction on the normal force, mu (f_z - m g), plus the tether's drag (between zero, the
// trailing tether still at rest, and mu_t m_t g, all of it sliding); 10 % for the capsule's
// stick-slip and its sideways wander (~1 cm), over which the averages are taken. The lag that
// pull needs is bounded by the magnetic model's friction-limited lag for a capsule sliding with
// its heading along the local field (+5 mm for the pitch and wander the point model leaves out).
// Measured: lag 4.7 cm (Bullet's rows, 10 links, 10 iterations), 5.1 cm (soft contacts, the scene's
// 30 links at 2 ms; 5.0 at 1 ms) against the model's 7.1 cm: the capsule pitched toward the EPM also rocks forward on its rounded ends,
// which needs less pull than sliding, so the model's lag is an upper bound, not a prediction.
TEST_P(PhysicsDrag, CapsuleFollowsEpmSlidingAtTheFrictionLimit) {
  const Scene s = DragScene(1e-3, GetParam());
  const DragTrace* coarse_ = &coarse();
  const DragTrace* fine_ = &fine();
  ASSERT_TRUE(coarse_->summary.ok) << coarse_->summary.status;
  const double mu = std::min(s.capsule.friction, s.barriers[0].friction);
  const double tether_drag = s.tether.params.friction * s.tether.params.mass * -s.physics.gravity.z();
  const double lag_hi = FrictionLimitedLag(s, coarse_->X_WE_end, tether_drag);
  std::printf("lag %.4f m (half the step: %.4f m), model bound %.4f m; pull %.3f N, mu N %.3f N; travel capsule %.4f m, EPM %.4f m\n",
              coarse_->mean_lag, fine_->mean_lag, lag_hi, coarse_->mean_pull,
              mu * coarse_->mean_normal, coarse_->capsule_travel, coarse_->epm_travel);
  EXPECT_GT(coarse_->epm_travel, 0.11);  // 12 cm scripted, minus the servo's start-up
  EXPECT_GT(coarse_->mean_pull, 0.9 * mu * coarse_->mean_normal);
  EXPECT_LT(coarse_->mean_pull, 1.1 * (mu * coarse_->mean_normal + tether_drag));
  EXPECT_GT(coarse_->mean_lag, 0.0);
  EXPECT_LE(coarse_->mean_lag, lag_hi + 0.005);
  // it moved with the EPM: all of the EPM's travel but the lag it built up (plus the same 5 mm)
  EXPECT_GE(coarse_->capsule_travel, coarse_->epm_travel - lag_hi - 0.005)
      << "capsule " << coarse_->capsule_travel << " m, EPM " << coarse_->epm_travel << " m";
}

TEST_P(PhysicsDrag, CapsuleNeverPenetratesTheBarrierBeyondOneMillimetre) {
  EXPECT_LT(coarse().max_penetration, 1e-3);
  EXPECT_LT(fine().max_penetration, 1e-3);
}

// Halving the step changes the drag little: the lag and the travel within 5 mm (~10 % of the lag;
// the capsule's stick-slip along the plate moves it by a few mm either way; measured 3.0 mm with
// Bullet's rows at 1 / 0.5 ms, 0.5 mm with the soft contacts at 2 / 1 ms).
TEST_P(PhysicsDrag, HalvingTheStepChangesTheDragLittle) {
  ASSERT_TRUE(fine().summary.ok) << fine().summary.status;
  EXPECT_NEAR(fine().mean_lag, coarse().mean_lag, 0.005);
  EXPECT_NEAR(fine().capsule_travel, coarse().capsule_travel, 0.005);
}

// A coarse tether follows too: its contact points are at most two tether diameters apart
// (tether_builder.cc); with only two per link, links of 60 mm and longer catch a post's edge with
// their free middle and hold the capsule back (6 and 8 links stall at 1 and 2 ms, 10 links at 2 ms:
// the capsule moves 2.5 cm of the EPM's 12). A coarser tether drags a little more (6 and 10 links:
// 6.3 cm of travel against the 30-link tether's 7.0); a snag leaves 2.5 cm, so at least 80 %.
TEST(PhysicsDragCoarse, CoarseTethersDoNotSnagOnThePosts) {
  const DragTrace fine_tether = RunDrag(DragScene(2e-3, "soft"));
  for (int links : {6, 10}) {
    const DragTrace t = RunDrag(DragScene(2e-3, "soft", links));
    ASSERT_TRUE(t.summary.ok) << t.summary.status;
    EXPECT_GT(t.capsule_travel, 0.8 * fine_tether.capsule_travel) << links << " links";
  }
}

INSTANTIATE_TEST_SUITE_P(Contact, PhysicsDrag, ::testing::Values("soft", "bullet"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace capsim::sim
