// Exact (finite-finite) wrench: reference tables, the exact-point limit, grid convergence, Newton's
// third law and rotation invariance.
#include <gtest/gtest.h>

#include <cstdio>

#include "magnetics/cylinder_field.h"
#include "magnetics/exact_wrench.h"
#include "magnetics/wrench.h"
#include "magnetics/wrench_reaction.h"
#include "tests/magnetics/wrench_test_util.h"

namespace capsim::magnetics {
namespace {

using wrench_test::Config;
using wrench_test::RandomConfigs;
using wrench_test::RelativeError;

const MagnetPair kPaper{};
const Eigen::Vector3d kZ = Eigen::Vector3d::UnitZ();
constexpr double kTableD[] = {0.060, 0.080, 0.100, 0.120, 0.150, 0.200};

MagnetPair WithGrid(int axial, int azimuthal) {
  MagnetPair m;
  m.exact_axial_nodes = axial;
  m.exact_azimuthal_nodes = azimuthal;
  return m;
}
// Converged reference grid: at the 3.6 mm gap it agrees with 24 x 384 to ~1e-14 (face-on) and
// ~1e-9 (near the edge ring).
const MagnetPair kConverged = WithGrid(32, 512);

// Difference of two wrenches normalized by what the field could exert on the capsule dipole at c.p
// (|m_c| |gradB| for the force, |m_c| |B| for the torque), so that poses whose force or torque
// vanishes or nearly vanishes by symmetry are still measured on a meaningful scale.
struct ScaledDifference {
  double force;
  double torque;
};
ScaledDifference Scaled(const Wrench& w, const Wrench& ref, const Config& c) {
  const Eigen::Matrix3d R_WE = Eigen::Quaterniond::FromTwoVectors(kZ, c.ma).toRotationMatrix();
  Eigen::Vector3d B;
  Eigen::Matrix3d gradB;
  CalcCylinderFieldAndGradient(kPaper.epm, R_WE.transpose() * c.p, &B, &gradB);
  const double mc = DipoleMomentMagnitude(kPaper.capsule);
  return {(w.force - ref.force).norm() / std::max(ref.force.norm(), mc * gradB.norm()),
          (w.torque - ref.torque).norm() / std::max(ref.torque.norm(), mc * B.norm())};
}

// Scaled error of a grid against the converged grid, force and torque together.
double NormalizedError(const MagnetPair& grid, const Config& c) {
  const Wrench ref = CalcWrench(WrenchModel::kExact, kConverged, c.p, c.ma, c.mc);
  const Wrench w = CalcWrench(WrenchModel::kExact, grid, c.p, c.ma, c.mc);
  const ScaledDifference d = Scaled(w, ref, c);
  return std::max(d.force, d.torque);
}

// Table rows of docs/magnetics.md have 6 significant digits (<= 1.1e-6 relative rounding); the
// default grid is within 5e-7 of converged face-on at the 3.6 mm gap (below): 2e-6 relative.
constexpr double kTableTolerance = 2e-6;

TEST(ExactWrench, MatchesCoaxialTable) {
  const double fz[] = {-16.2551, -11.1753, -6.25920, -3.40767, -1.47972, -0.474757};
  for (int i = 0; i < 6; ++i) {
    const Wrench w = CalcWrench(WrenchModel::kExact, kPaper, kTableD[i] * kZ, kZ, kZ);
    EXPECT_NEAR(w.force.z(), fz[i], kTableTolerance * std::abs(fz[i])) << "d = " << kTableD[i];
    EXPECT_LT(w.force.head<2>().norm(), 1e-12 * std::abs(fz[i]));
    EXPECT_LT(w.torque.norm(), 1e-12 * std::abs(fz[i]) * kPaper.capsule.radius);
  }
}

TEST(ExactWrench, MatchesMidPlaneTable) {
  const double fx[] = {-6.32697, -4.30237, -2.48923, -1.41169, -0.644951, -0.218033};
  for (int i = 0; i < 6; ++i) {
    const Wrench w =
        CalcWrench(WrenchModel::kExact, kPaper, Eigen::Vector3d(kTableD[i], 0, 0), kZ, -kZ);
    EXPECT_NEAR(w.force.x(), fx[i], kTableTolerance * std::abs(fx[i])) << "d = " << kTableD[i];
    EXPECT_LT(w.force.tail<2>().norm(), 1e-12 * std::abs(fx[i]));
    EXPECT_LT(w.torque.norm(), 1e-12 * std::abs(fx[i]) * kPaper.capsule.radius);
  }
}

// docs/magnetics.md: the point capsule in the exact EPM field is within 0.16 % of the force
// and 0.3 % of the torque of the finite-finite model. Measured here, at the table distances:
// - the table poses (heading along the local field): force within 0.163 % (60 mm mid-plane row;
//   quoted rounded as 0.16 %), so 0.17 %;
// - headings tilted 0.1-1.57 rad from them: force within 0.18 % of itself; torque within 0.3 % of
//   |m_c| |B| (the torque at a right angle). Relative to the torque itself it is off by up to
//   0.71 % at small tilts, where the torque is small (the printed worst values show it).
TEST(ExactWrench, ExactPointIsWithinQuotedErrorAtTableDistances) {
  double worst_aligned = 0, worst_f = 0, worst_t = 0, worst_t_own = 0;
  for (double d : kTableD) {
    for (const Eigen::Vector3d& dir : {Eigen::Vector3d(kZ), Eigen::Vector3d(1, 0, 0)}) {
      for (double tilt : {0.0, 0.1, 0.3, 0.7853981633974483, 1.2, 1.5707963267948966}) {
        const Eigen::Vector3d base = dir.z() > 0 ? kZ : -kZ;  // the table pose at tilt 0
        const Config c{d * dir, kZ, Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()) * base};
        const Wrench ex = CalcWrench(WrenchModel::kExact, kPaper, c.p, c.ma, c.mc);
        const Wrench ep = CalcWrench(WrenchModel::kExactPoint, kPaper, c.p, c.ma, c.mc);
        const double ef = RelativeError(ep.force, ex.force);
        if (tilt == 0) {
          worst_aligned = std::max(worst_aligned, ef);
          EXPECT_LT(ef, 1.7e-3) << "d = " << d;
          continue;
        }
        worst_f = std::max(worst_f, ef);
        EXPECT_LT(ef, 1.8e-3) << "d = " << d << " tilt = " << tilt;
        const double et = Scaled(ep, ex, c).torque;
        worst_t = std::max(worst_t, et);
        worst_t_own = std::max(worst_t_own, RelativeError(ep.torque, ex.torque));
        EXPECT_LT(et, 3e-3) << "d = " << d << " tilt = " << tilt;
      }
    }
  }
  std::printf(
      "exact-point vs exact at table distances: table poses force %.3f %%; tilted force "
      "%.3f %%, torque %.3f %% of |m_c||B| (%.3f %% of itself)\n",
      100 * worst_aligned, 100 * worst_f, 100 * worst_t, 100 * worst_t_own);
}

// The capsule magnet is a dipole plus an octupole (its quadrupole vanishes by symmetry), so
// the scaled difference exact - exact-point falls like (R_c / r)^2: ~4x per doubling of r (within
// 15 %: the next term is (R_c / r)^2 smaller again, and the EPM's (R_a / r)^2 field correction
// shifts the ratio at 0.5 m by ~2 %), and it is below 1e-4 at 1 m ((R_c / r)^2 = 3e-5).
TEST(ExactWrench, TendsToExactPointFarAway) {
  for (const Config& c : RandomConfigs(kPaper, 10, 0.5, 0.5, 51)) {
    auto rel = [&](double scale) {
      const Config cs{scale * c.p, c.ma, c.mc};
      const Wrench ex = CalcWrench(WrenchModel::kExact, kPaper, cs.p, cs.ma, cs.mc);
      const Wrench ep = CalcWrench(WrenchModel::kExactPoint, kPaper, cs.p, cs.ma, cs.mc);
      const ScaledDifference d = Scaled(ep, ex, cs);
      return std::max(d.force, d.torque);
    };
    const double r_half = rel(1.0), r_one = rel(2.0), r_two = rel(4.0);
    EXPECT_LT(r_one, 1e-4);
    EXPECT_NEAR(r_half / r_one, 4.0, 0.6);
    EXPECT_NEAR(r_one / r_two, 4.0, 0.6);
  }
}

// Distance between the capsule magnet (centre p, axis c) and the EPM cylinder, by the exact EPM
// signed distance sampled densely over the capsule magnet's surface (41 x 120 side, 41 x 120 per
// end face: sampling error < R_c (pi / 120)^2 / 2 ~ 2 um on a 3.6 mm gap).
double Gap(const Eigen::Vector3d& p, const Eigen::Vector3d& c) {
  auto sdf = [](const Eigen::Vector3d& x) {
    const double dr = x.head<2>().norm() - kPaper.epm.radius;
    const double dz = std::abs(x.z()) - 0.5 * kPaper.epm.length;
    if (dr <= 0 && dz <= 0) return std::max(dr, dz);
    return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0));
  };
  const Eigen::Vector3d t =
      std::abs(c.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = (t - t.dot(c) * c).normalized(), e2 = c.cross(e1);
  const double rc = kPaper.capsule.radius, hl = 0.5 * kPaper.capsule.length;
  double best = 1e9;
  for (int i = 0; i <= 40; ++i) {
    for (int j = 0; j < 120; ++j) {
      const double phi = 2 * kPi * j / 120;
      const Eigen::Vector3d n = std::cos(phi) * e1 + std::sin(phi) * e2;
      best = std::min(best, sdf(p + rc * n + (-hl + 2 * hl * i / 40.0) * c));
      best = std::min(
          {best, sdf(p + rc * i / 40.0 * n + hl * c), sdf(p + rc * i / 40.0 * n - hl * c)});
    }
  }
  return best;
}

// Capsule pose along `dir` at the given gap from the EPM (bisection on the distance of its centre).
Config AtGap(const Eigen::Vector3d& dir, const Eigen::Vector3d& mc, double gap) {
  double lo = 0.05, hi = 0.2;
  for (int it = 0; it < 30; ++it) {
    const double mid = 0.5 * (lo + hi);
    (Gap(mid * dir, mc) < gap ? lo : hi) = mid;
  }
  return Config{hi * dir, kZ, mc};
}

// The default grid (3 x 8) converges to 1e-6 of the converged grid at a 3.6 mm gap where the
// capsule faces the EPM's end face or side wall (on its axis or in its mid-plane), for any capsule
// heading: measured worst 4.9e-7 over 150 headings.
TEST(ExactWrench, DefaultGridConvergesToOnePpmAt3p6mmGapFaceOn) {
  std::mt19937_64 rng(52);
  double worst = 0;
  for (int k = 0; k < 24; ++k) {
    const Eigen::Vector3d mc = wrench_test::RandomUnit(&rng);
    const Eigen::Vector3d side = wrench_test::RandomUnit(&rng);
    const Eigen::Vector3d dir = k % 3 == 0   ? Eigen::Vector3d(kZ)
                                : k % 3 == 1 ? Eigen::Vector3d(-kZ)
                                             : Eigen::Vector3d(side.x(), side.y(), 0).normalized();
    const Config c = AtGap(dir, mc, 0.0036);
    ASSERT_STREQ(ValidateWrenchInput(kPaper, c.p, c.ma, c.mc), "");
    worst = std::max(worst, NormalizedError(kPaper, c));
  }
  std::printf("default 3 x 8 grid, 3.6 mm gap, face-on: worst normalized error %.2e\n", worst);
  EXPECT_LT(worst, 1e-6);
}

// Facing the EPM's edge ring the field varies on the scale of the gap itself and 3 x 8 is only
// ~1e-3 accurate at 3.6 mm (measured worst 3.8e-3 over 200 random poses; 2e-5 at a 20 mm gap).
// 8 x 24 reaches 1e-6 in any pose (measured worst 4.8e-7). Documented in exact_wrench.h.
TEST(ExactWrench, FinerGridConvergesToOnePpmAt3p6mmGapInAnyPose) {
  std::mt19937_64 rng(53);
  double worst_fine = 0, worst_default = 0;
  for (int k = 0; k < 16; ++k) {
    const Eigen::Vector3d mc = wrench_test::RandomUnit(&rng);
    // directions toward the edge ring region (both rims) and random ones
    Eigen::Vector3d dir = wrench_test::RandomUnit(&rng);
    if (k % 2 == 0)
      dir = Eigen::Vector3d(dir.x(), dir.y(), 0).normalized() + (k % 4 == 0 ? kZ : -kZ);
    const Config c = AtGap(dir.normalized(), mc, 0.0036);
    worst_fine = std::max(worst_fine, NormalizedError(WithGrid(8, 24), c));
    worst_default = std::max(worst_default, NormalizedError(kPaper, c));
  }
  std::printf("3.6 mm gap, any pose: worst normalized error 8 x 24 %.2e, default 3 x 8 %.2e\n",
              worst_fine, worst_default);
  EXPECT_LT(worst_fine, 1e-6);
  EXPECT_LT(worst_default, 1e-2);  // regression guard on the documented default accuracy
}

// Newton's third law, computed independently: the wrench on the EPM is the sheet integral over the
// EPM's own side wall in the capsule magnet's exact field (roles swapped: the EPM is the integrated
// magnet at -p), and must equal CalcReactionOnEpm (force -f, torque -tau - p x f about the EPM
// centre). The EPM wall needs a fine grid (its 101.6 mm height in a field varying on ~|p|): 32 x
// 256 is converged to ~1e-9 at |p| >= 90 mm; both sides to 1e-7 relative (torque relative to |tau|
// + |p||f|).
TEST(ExactWrench, ReactionOnEpmMatchesSheetIntegralOverTheEpm) {
  MagnetPair swapped = WithGrid(32, 256);
  std::swap(swapped.epm, swapped.capsule);
  for (const Config& c : RandomConfigs(kPaper, 12, 0.09, 0.2, 54)) {
    const Wrench on_c = CalcWrench(WrenchModel::kExact, kConverged, c.p, c.ma, c.mc);
    const Wrench on_a = CalcWrench(WrenchModel::kExact, swapped, -c.p, c.mc, c.ma);
    const Wrench reaction = CalcReactionOnEpm(c.p, on_c);
    EXPECT_LT(RelativeError(on_a.force, reaction.force), 1e-7);
    EXPECT_LT((on_a.torque - reaction.torque).norm(),
              1e-7 * (on_c.torque.norm() + c.p.norm() * on_c.force.norm()));
  }
}

// Rigid rotation of (p, ma, mc) rotates the wrench. The quadrature grid is oriented from (p, ma,
// mc) themselves, so this holds to rounding (1e-12), not merely to quadrature error.
TEST(ExactWrench, RotatesWithTheConfiguration) {
  std::mt19937_64 rng(55);
  for (const Config& c : RandomConfigs(kPaper, 100, 0.06, 0.3, 56)) {
    const Eigen::Matrix3d Q = wrench_test::RandomRotation(&rng);
    const Wrench w = CalcWrench(WrenchModel::kExact, kPaper, c.p, c.ma, c.mc);
    const Wrench wq = CalcWrench(WrenchModel::kExact, kPaper, Q * c.p, Q * c.ma, Q * c.mc);
    EXPECT_LT(RelativeError(wq.force, Q * w.force), 1e-12);
    EXPECT_LT(RelativeError(wq.torque, Q * w.torque), 1e-12);
  }
}

// The exact wrench is linear in mc_hat (|M| scales with |mc_hat|), like the point models.
TEST(ExactWrench, ScalesLinearlyWithCapsuleMoment) {
  const Config c{Eigen::Vector3d(0.03, -0.04, 0.09), kZ, Eigen::Vector3d(0.6, 0, 0.8)};
  const Wrench w1 = CalcWrench(WrenchModel::kExact, kPaper, c.p, c.ma, c.mc);
  const Wrench w2 = CalcWrench(WrenchModel::kExact, kPaper, c.p, c.ma, 2.5 * c.mc);
  EXPECT_LT(RelativeError(w2.force, 2.5 * w1.force), 1e-14);
  EXPECT_LT(RelativeError(w2.torque, 2.5 * w1.torque), 1e-14);
}

}  // namespace
}  // namespace capsim::magnetics
