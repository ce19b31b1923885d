// ValidateWrenchInput, ParseWrenchModel and WrenchModelName.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "magnetics/wrench.h"

namespace capsim::magnetics {
namespace {

using ::testing::MatchesRegex;

const Eigen::Vector3d kP(0.03, -0.02, -0.12);
const Eigen::Vector3d kZ = Eigen::Vector3d::UnitZ();
const Eigen::Vector3d kX = Eigen::Vector3d::UnitX();

std::string Check(const MagnetPair& m, const Eigen::Vector3d& p, const Eigen::Vector3d& ma,
                  const Eigen::Vector3d& mc) {
  return ValidateWrenchInput(m, p, ma, mc);
}

TEST(ValidateWrenchInput, AcceptsThePaperMagnetsAtTheTableDistances) {
  for (double d : {0.060, 0.080, 0.100, 0.120, 0.150, 0.200}) {
    EXPECT_EQ(Check(MagnetPair{}, Eigen::Vector3d(0, 0, d), kZ, kZ), "");
    EXPECT_EQ(Check(MagnetPair{}, Eigen::Vector3d(d, 0, 0), kZ, -kZ), "");
    EXPECT_EQ(Check(MagnetPair{}, Eigen::Vector3d(0, 0, -d), kZ, kX), "");
  }
}

TEST(ValidateWrenchInput, RejectsZeroAndNonFiniteVectorsNamingTheArgument) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const MagnetPair m{};
  EXPECT_THAT(Check(m, kP, Eigen::Vector3d::Zero(), kZ), MatchesRegex("ma: zero vector.*"));
  EXPECT_THAT(Check(m, kP, kZ, Eigen::Vector3d::Zero()), MatchesRegex("mc: zero vector.*"));
  EXPECT_THAT(Check(m, kP, Eigen::Vector3d(nan, 0, 1), kZ), MatchesRegex("ma: .*finite.*"));
  EXPECT_THAT(Check(m, kP, kZ, Eigen::Vector3d(0, inf, 0)), MatchesRegex("mc: .*finite.*"));
  EXPECT_THAT(Check(m, Eigen::Vector3d(0, 0, nan), kZ, kZ), MatchesRegex("p: .*finite.*"));
  EXPECT_THAT(Check(m, Eigen::Vector3d(-inf, 0, 0.2), kZ, kZ), MatchesRegex("p: .*finite.*"));
  EXPECT_THAT(Check(m, kP, Eigen::Vector3d(0, 0, 2), kZ), MatchesRegex("ma: expected a unit.*"));
  EXPECT_THAT(Check(m, kP, kZ, 0.5 * kX), MatchesRegex("mc: expected a unit.*"));
}

TEST(ValidateWrenchInput, RejectsNonPositiveOrNonFiniteSizesNamingTheField) {
  const struct {
    void (*edit)(MagnetPair*);
    const char* pattern;
  } cases[] = {
      {[](MagnetPair* m) { m->epm.radius = -0.01; }, "epm.radius: expected .*> 0"},
      {[](MagnetPair* m) { m->epm.length = 0; }, "epm.length: expected .*> 0"},
      {[](MagnetPair* m) { m->epm.remanence = 0; }, "epm.remanence: expected .*nonzero.*"},
      {[](MagnetPair* m) { m->capsule.radius = -1; }, "capsule.radius: expected .*> 0"},
      {[](MagnetPair* m) { m->capsule.length = -0.002; }, "capsule.length: expected .*> 0"},
      {[](MagnetPair* m) { m->capsule.remanence = std::numeric_limits<double>::infinity(); },
       "capsule.remanence: expected a finite.*"},
      {[](MagnetPair* m) { m->exact_axial_nodes = 0; }, "exact_axial_nodes: expected .*"},
      {[](MagnetPair* m) { m->exact_azimuthal_nodes = 2; }, "exact_azimuthal_nodes: expected .*"},
  };
  for (const auto& c : cases) {
    MagnetPair m{};
    c.edit(&m);
    EXPECT_THAT(Check(m, kP, kZ, kZ), MatchesRegex(c.pattern));
  }
}

TEST(ValidateWrenchInput, RejectsCoincidentCentres) {
  EXPECT_EQ(Check(MagnetPair{}, Eigen::Vector3d::Zero(), kZ, kZ), "p: coincident magnet centres");
}

// Decision (magnetics/wrench.cc): the capsule magnet's bounding sphere, radius
// sqrt(R_c^2 + L_c^2 / 4) = 7.857 mm for the paper's capsule, must clear the EPM cylinder.
TEST(ValidateWrenchInput, RejectsCapsuleOverlappingTheEpm) {
  const MagnetPair m{};
  const double r_bound = std::hypot(m.capsule.radius, 0.5 * m.capsule.length);
  const double top = 0.5 * m.epm.length, side = m.epm.radius;
  const char* overlap = "p: capsule magnet overlaps the EPM.*";
  // centre inside the EPM, on its axis and off it
  EXPECT_THAT(Check(m, Eigen::Vector3d(0, 0, 0.01), kZ, kZ), MatchesRegex(overlap));
  EXPECT_THAT(Check(m, Eigen::Vector3d(0.02, 0.01, -0.03), kZ, kX), MatchesRegex(overlap));
  // just inside / just outside the bounding-sphere clearance above the top face and beside the wall
  EXPECT_THAT(Check(m, Eigen::Vector3d(0, 0, top + 0.999 * r_bound), kZ, kZ),
              MatchesRegex(overlap));
  EXPECT_EQ(Check(m, Eigen::Vector3d(0, 0, top + 1.001 * r_bound), kZ, kZ), "");
  EXPECT_THAT(Check(m, Eigen::Vector3d(0, side + 0.999 * r_bound, 0), kZ, kZ),
              MatchesRegex(overlap));
  EXPECT_EQ(Check(m, Eigen::Vector3d(0, side + 1.001 * r_bound, 0), kZ, kZ), "");
  // near the edge ring the clearance is measured to the ring (Euclidean), not per face
  const double diag = 1.001 * r_bound / std::sqrt(2.0);
  EXPECT_EQ(Check(m, Eigen::Vector3d(side + diag, 0, top + diag), kZ, kZ), "");
  const double diag_in = 0.999 * r_bound / std::sqrt(2.0);
  EXPECT_THAT(Check(m, Eigen::Vector3d(side + diag_in, 0, top + diag_in), kZ, kZ),
              MatchesRegex(overlap));
  // the EPM frame follows ma: the same point is inside for one axis and outside for another
  EXPECT_EQ(Check(m, Eigen::Vector3d(0, 0, 0.09), kX, kZ), "");
  EXPECT_THAT(Check(m, Eigen::Vector3d(0.055, 0, 0), kX, kZ), MatchesRegex(overlap));
}

TEST(WrenchModelNames, ParseAndNameRoundTrip) {
  for (WrenchModel model : {WrenchModel::kDipole, WrenchModel::kExactPoint, WrenchModel::kExact}) {
    WrenchModel parsed;
    ASSERT_TRUE(ParseWrenchModel(WrenchModelName(model), &parsed));
    EXPECT_EQ(parsed, model);
  }
  WrenchModel m = WrenchModel::kDipole;
  EXPECT_FALSE(ParseWrenchModel("Exact", &m));
  EXPECT_FALSE(ParseWrenchModel("exact_point", &m));
  EXPECT_FALSE(ParseWrenchModel("", &m));
  EXPECT_FALSE(ParseWrenchModel(nullptr, &m));
  EXPECT_EQ(m, WrenchModel::kDipole);  // untouched on failure
}

}  // namespace
}  // namespace capsim::magnetics
