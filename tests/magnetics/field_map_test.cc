// Field map: interpolation against the exact model, symmetry, derivatives, file round trip and
// every kind of bad file. The exact model itself is tested in cylinder_field_test.cc; here it is
// the reference the map must reproduce.
#include "magnetics/field_map.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "magnetics/cylinder_field.h"
#include "magnetics/field_map_error.h"
#include "magnetics/field_map_io.h"

namespace capsim::magnetics {
namespace {

using ::testing::HasSubstr;

// A small EPM map used by most tests: 2 mm step over [0, 0.2] x [0, 0.2] m (101 x 101 nodes).
const FieldMapGridSpec kEpmGrid{0.2, 0.2, 0.002};

const FieldMap& EpmMap() {
  static const FieldMap map = [] {
    FieldMap m;
    std::string error;
    EXPECT_TRUE(BuildFieldMap(kPaperEpm, kEpmGrid, &m, &error)) << error;
    return m;
  }();
  return map;
}

// ctest runs each test as its own process, possibly in parallel: the pid keeps their files apart.
std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "capsim_fmap_" + std::to_string(getpid()) + "_" + name;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void WriteAll(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

bool FileExists(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f != nullptr) std::fclose(f);
  return f != nullptr;
}

// Independent FNV-1a 64 (the test's own, to forge files whose checksum is right but data is bad).
std::uint64_t Fnv1a(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

// Splits a saved file into header (through "end_header\n") and data.
void SplitFile(const std::string& file, std::string* header, std::string* data) {
  const std::string marker = "end_header\n";
  const std::size_t at = file.find(marker);
  ASSERT_NE(at, std::string::npos);
  *header = file.substr(0, at + marker.size());
  *data = file.substr(at + marker.size());
}

std::string ReplaceLine(const std::string& header, const std::string& key,
                        const std::string& new_line) {
  const std::size_t at = header.find("\n" + key + " ");
  EXPECT_NE(at, std::string::npos) << key;
  const std::size_t end = header.find('\n', at + 1);
  return header.substr(0, at + 1) + new_line + header.substr(end);
}

std::string ChecksumLine(const std::string& data) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "checksum fnv1a64 %016llx",
                static_cast<unsigned long long>(Fnv1a(data)));
  return buf;
}

// ---- building and interpolation ----------------------------------------------------------

TEST(FieldMap, CoversAtLeastTheRequestedExtentInWholeSteps) {
  const FieldMap& map = EpmMap();
  ASSERT_FALSE(map.empty());
  EXPECT_EQ(map.n_rho(), 101);
  EXPECT_EQ(map.n_z(), 101);
  FieldMap odd;
  std::string error;
  // 0.0101 / 0.002 = 5.05 steps: rounded up to 6 steps, 7 nodes
  ASSERT_TRUE(BuildFieldMap(kPaperCapsule, {0.0101, 0.0101, 0.002}, &odd, &error)) << error;
  EXPECT_EQ(odd.n_rho(), 7);
  EXPECT_GE(odd.rho_max(), 0.0101);
}

TEST(FieldMap, RejectsInvalidSpecNamingTheField) {
  FieldMap map;
  std::string error;
  EXPECT_FALSE(BuildFieldMap(kPaperEpm, {0.2, 0.2, -1e-3}, &map, &error));
  EXPECT_THAT(error, HasSubstr("step"));
  EXPECT_TRUE(map.empty());
  EXPECT_FALSE(BuildFieldMap(kPaperEpm, {0.2, std::nan(""), 1e-3}, &map, &error));
  EXPECT_THAT(error, HasSubstr("z_max"));
  EXPECT_FALSE(BuildFieldMap({-0.01, 0.02, 1.4}, {0.2, 0.2, 1e-3}, &map, &error));
  EXPECT_THAT(error, HasSubstr("radius"));
  EXPECT_FALSE(BuildFieldMap(kPaperEpm, {10, 10, 1e-4}, &map, &error));
  EXPECT_THAT(error, HasSubstr("limit"));
}

// Hermite weights at t = s = 0 are exactly (1, 0, 0, 0), so a lookup at a node returns the stored
// node values bit for bit. Those are the exact model's, from its Hessian routine; its plain (rho,
// z) routine takes another arithmetic path, so the two agree to rounding (1e-13 relative), not
// bits.
TEST(FieldMap, ReproducesExactModelAtNodes) {
  const FieldMap& map = EpmMap();
  for (int j = 0; j < map.n_z() - 1; j += 7) {
    for (int i = 0; i < map.n_rho() - 1; i += 5) {
      if (!map.IsCellValid(i, j)) continue;
      Eigen::Vector2d b;
      ASSERT_EQ(map.LookupRhoZ(map.rho_at(i), map.z_at(j), &b), FieldMapStatus::kOk);
      const Eigen::Vector2d exact = CalcCylinderFieldRhoZ(kPaperEpm, map.rho_at(i), map.z_at(j));
      EXPECT_EQ(b[0], map.node(i, j)[kBrho]) << i << " " << j;
      EXPECT_EQ(b[1], map.node(i, j)[kBz]) << i << " " << j;
      EXPECT_NEAR(b[0], exact[0], 1e-13 * exact.norm()) << i << " " << j;
      EXPECT_NEAR(b[1], exact[1], 1e-13 * exact.norm()) << i << " " << j;
    }
  }
}

// Random off-node points (a different, unstructured sample from the report's regular pattern)
// stay within the reported maximum. The report's 5 x 5 pattern per cell samples the Hermite error,
// a smooth function vanishing at the corners, at spacing h/5; its true cell maximum exceeds the
// sampled one by at most a few percent. The margin 1.25 allows for that and nothing more: a report
// that sampled badly (or a lookup that disagreed with it) would fail here.
TEST(FieldMap, RandomPointErrorWithinReportedBound) {
  const FieldMap& map = EpmMap();
  const double clearance = 0.01;  // m
  const FieldMapErrorReport report = MeasureFieldMapError(map, {5, clearance});
  ASSERT_GT(report.samples, 100000);
  std::mt19937_64 rng(20161);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0;
  double worst = 0;
  for (int k = 0; k < 20000; ++k) {
    const double rho = 0.2 * u(rng);
    const double z = 0.2 * (2 * u(rng) - 1);
    if (DistanceToSideWall(kPaperEpm, rho, z) < clearance) continue;
    const double phi = 2 * kPi * u(rng);
    const Eigen::Vector3d p(rho * std::cos(phi), rho * std::sin(phi), z);
    Eigen::Vector3d b;
    ASSERT_EQ(map.Lookup(p, &b), FieldMapStatus::kOk) << p.transpose();
    const Eigen::Vector3d exact = CalcCylinderField(kPaperEpm, p);
    worst = std::fmax(worst, (b - exact).norm() / exact.norm());
    ++checked;
  }
  EXPECT_GT(checked, 15000);
  EXPECT_LE(worst, 1.25 * report.max_relative_error);
  EXPECT_LE(report.rms_relative_error, report.max_relative_error);
  std::printf("EPM map, step 2 mm, clearance 10 mm: reported max %.3e rms %.3e, random max %.3e\n",
              report.max_relative_error, report.rms_relative_error, worst);
}

// Bicubic Hermite with exact node derivatives converges as h^4 where the field is smooth. Halving
// the step over a fixed region (clear of the wall by 20 mm, so every map covers the same points)
// must cut the max error by close to 2^4 = 16: the band [12, 20] admits the approach to the
// asymptotic range at 4 mm (measured 14.4, then 15.8) but not an O(h^3) scheme (8) or a wrong one.
TEST(FieldMap, ErrorFallsAsFourthPowerOfStep) {
  const std::vector<FieldMapErrorReport> r =
      MeasureFieldMapErrorVsStep(kPaperEpm, {0.2, 0.2, 0}, {0.004, 0.002, 0.001}, {3, 0.02});
  ASSERT_EQ(r.size(), 3u);
  for (const auto& x : r) {
    ASSERT_GT(x.samples, 0);
    std::printf("step %.4f m: max rel %.3e, rms rel %.3e (%lld samples)\n", x.step,
                x.max_relative_error, x.rms_relative_error, static_cast<long long>(x.samples));
  }
  for (int k = 0; k < 2; ++k) {
    EXPECT_GT(r[k].max_relative_error / r[k + 1].max_relative_error, 12.0) << k;
    EXPECT_LT(r[k].max_relative_error / r[k + 1].max_relative_error, 20.0) << k;
  }
}

// The map's accuracy where localization works (20 mm or more off the magnet) at a 2 mm step: the
// h^4 law above puts it near 1e-6; 1e-5 relative is 10 um at 100 mm through |gradB|/|B| ~ 3/r.
TEST(FieldMap, TwoMillimetreStepIsAccurateClearOfTheMagnet) {
  const FieldMapErrorReport r = MeasureFieldMapError(EpmMap(), {5, 0.02});
  EXPECT_LT(r.max_relative_error, 1e-5);
}

// Mirror z -> -z: B_z even, B_rho odd; rotation about Ez: B rotates with the point. Both hold for
// the lookup exactly (the same cell and weights are used), up to the rounding of rho by sqrt and
// of the rotated coordinates, ~1e-15 relative.
TEST(FieldMap, LookupHasTheCylinderSymmetries) {
  const FieldMap& map = EpmMap();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.14, 0.14);
  int checked = 0;
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    Eigen::Vector3d b, b_mirror;
    if (map.Lookup(p, &b) != FieldMapStatus::kOk) continue;
    ASSERT_EQ(map.Lookup(Eigen::Vector3d(p.x(), p.y(), -p.z()), &b_mirror), FieldMapStatus::kOk);
    EXPECT_EQ(b_mirror.x(), -b.x());
    EXPECT_EQ(b_mirror.y(), -b.y());
    EXPECT_EQ(b_mirror.z(), b.z());
    const double phi = 0.7 + k;
    const Eigen::Matrix2d R = Eigen::Rotation2Dd(phi).toRotationMatrix();
    const Eigen::Vector2d xy = R * p.head<2>();
    Eigen::Vector3d b_rot;
    ASSERT_EQ(map.Lookup(Eigen::Vector3d(xy.x(), xy.y(), p.z()), &b_rot), FieldMapStatus::kOk);
    const Eigen::Vector2d expected_xy = R * b.head<2>();
    EXPECT_NEAR(b_rot.x(), expected_xy.x(), 1e-13 * b.norm());
    EXPECT_NEAR(b_rot.y(), expected_xy.y(), 1e-13 * b.norm());
    EXPECT_NEAR(b_rot.z(), b.z(), 1e-13 * b.norm());
    ++checked;
  }
  EXPECT_GT(checked, 300);
  // on the axis B_rho vanishes and in the mid-plane B is axial, for the map as for the field
  Eigen::Vector3d b;
  ASSERT_EQ(map.Lookup(Eigen::Vector3d(0, 0, 0.0731), &b), FieldMapStatus::kOk);
  EXPECT_EQ(b.x(), 0);
  EXPECT_EQ(b.y(), 0);
  ASSERT_EQ(map.Lookup(Eigen::Vector3d(0.0731, 0.0123, 0), &b), FieldMapStatus::kOk);
  EXPECT_NEAR(b.x(), 0, 1e-14 * b.norm());
  EXPECT_NEAR(b.y(), 0, 1e-14 * b.norm());
}

// Central difference of the interpolant itself, hd = 1e-7 m within 2 mm cells: the cubic's
// truncation error hd^2 |f'''| / 6 with |f'''| <~ |dB| / step^2 is ~4e-10 |dB|; roundoff
// eps |B| / hd ~ 2e-10 T/m against |dB| ~ 1 T/m. Tolerance 1e-7 |dB| leaves a wide margin, yet a
// wrong basis derivative (an O(1) error) fails it.
TEST(FieldMap, LookupDerivativesMatchCentralDifference) {
  const FieldMap& map = EpmMap();
  const double hd = 1e-7;
  const double points[][2] = {
      {0.0731, 0.0123}, {0.1101, 0.0907}, {0.0003, 0.1201}, {0.0901, -0.0451}, {0.0201, 0.0702}};
  for (const auto& pt : points) {
    Eigen::Vector2d b;
    Eigen::Matrix2d db;
    ASSERT_EQ(map.LookupRhoZ(pt[0], pt[1], &b, &db), FieldMapStatus::kOk);
    Eigen::Vector2d bp, bm;
    ASSERT_EQ(map.LookupRhoZ(pt[0] + hd, pt[1], &bp), FieldMapStatus::kOk);
    ASSERT_EQ(map.LookupRhoZ(pt[0] - hd, pt[1], &bm), FieldMapStatus::kOk);
    const Eigen::Vector2d d_rho = (bp - bm) / (2 * hd);
    ASSERT_EQ(map.LookupRhoZ(pt[0], pt[1] + hd, &bp), FieldMapStatus::kOk);
    ASSERT_EQ(map.LookupRhoZ(pt[0], pt[1] - hd, &bm), FieldMapStatus::kOk);
    const Eigen::Vector2d d_z = (bp - bm) / (2 * hd);
    const double scale = db.norm();
    EXPECT_NEAR(db(0, 0), d_rho[0], 1e-7 * scale) << pt[0] << " " << pt[1];
    EXPECT_NEAR(db(1, 0), d_rho[1], 1e-7 * scale);
    EXPECT_NEAR(db(0, 1), d_z[0], 1e-7 * scale);
    EXPECT_NEAR(db(1, 1), d_z[1], 1e-7 * scale);
    // and the interpolated derivative tracks the exact gradient (O(h^3) error, ~1e-4 relative)
    Eigen::Vector3d B;
    Eigen::Matrix3d gradB;
    CalcCylinderFieldAndGradient(kPaperEpm, Eigen::Vector3d(pt[0], 0, pt[1]), &B, &gradB);
    EXPECT_NEAR(db(1, 1), gradB(2, 2), 1e-3 * gradB.norm());
    EXPECT_NEAR(db(0, 1), gradB(0, 2), 1e-3 * gradB.norm());
  }
}

// C1 across cell edges: the Hermite pieces on either side share the edge's values and slopes, so a
// lookup just below and just above an edge (1e-9 step apart) agrees to ~1e-9 of |dB| * step.
TEST(FieldMap, InterpolantIsContinuouslyDifferentiableAcrossCellEdges) {
  const FieldMap& map = EpmMap();
  const double edge = map.rho_at(40);
  const double eps = 1e-9 * map.step();
  for (double z : {0.0113, 0.0771, 0.151}) {
    Eigen::Vector2d bl, br;
    Eigen::Matrix2d dl, dr;
    ASSERT_EQ(map.LookupRhoZ(edge - eps, z, &bl, &dl), FieldMapStatus::kOk);
    ASSERT_EQ(map.LookupRhoZ(edge + eps, z, &br, &dr), FieldMapStatus::kOk);
    EXPECT_LT((bl - br).norm(), 1e-8 * bl.norm());
    EXPECT_LT((dl - dr).norm(), 1e-6 * dl.norm());
  }
}

TEST(FieldMap, ReportsStatusForPointsItCannotInterpolate) {
  const FieldMap& map = EpmMap();
  Eigen::Vector3d b(1, 2, 3);
  const Eigen::Vector3d untouched = b;
  EXPECT_EQ(map.Lookup(Eigen::Vector3d(0.25, 0, 0), &b), FieldMapStatus::kOutOfGrid);
  EXPECT_EQ(map.Lookup(Eigen::Vector3d(0.15, 0.15, 0), &b), FieldMapStatus::kOutOfGrid);
  EXPECT_EQ(map.Lookup(Eigen::Vector3d(0, 0, -0.21), &b), FieldMapStatus::kOutOfGrid);
  EXPECT_EQ(map.Lookup(Eigen::Vector3d(std::nan(""), 0, 0), &b), FieldMapStatus::kNonFinitePoint);
  EXPECT_EQ(map.Lookup(Eigen::Vector3d(0, 0, INFINITY), &b), FieldMapStatus::kNonFinitePoint);
  // on the side wall, and on the edge ring itself
  EXPECT_EQ(map.Lookup(Eigen::Vector3d(kPaperEpm.radius, 0, 0.01), &b),
            FieldMapStatus::kExcludedCell);
  EXPECT_EQ(map.Lookup(Eigen::Vector3d(0, kPaperEpm.radius, -0.5 * kPaperEpm.length), &b),
            FieldMapStatus::kExcludedCell);
  EXPECT_EQ(b, untouched);
  EXPECT_EQ(FieldMap().Lookup(Eigen::Vector3d(0.1, 0, 0), &b), FieldMapStatus::kEmptyMap);
  // inside the magnet, away from the wall, the field is smooth and the map serves it
  ASSERT_EQ(map.Lookup(Eigen::Vector3d(0.01, 0.01, 0.01), &b), FieldMapStatus::kOk);
  EXPECT_NEAR(b.z(), CalcCylinderField(kPaperEpm, Eigen::Vector3d(0.01, 0.01, 0.01)).z(),
              1e-5 * b.norm());
}

// Only cells whose closed rectangle meets the sheet rho = R, |z| <= L/2 are excluded: one column
// (two when R falls on a node line) over the rows up to L/2.
TEST(FieldMap, ExcludesExactlyTheCellsTouchingTheSideWall) {
  const FieldMap& map = EpmMap();
  int excluded = 0;
  for (int j = 0; j + 1 < map.n_z(); ++j) {
    for (int i = 0; i + 1 < map.n_rho(); ++i) {
      const bool touches = map.rho_at(i) <= kPaperEpm.radius &&
                           map.rho_at(i + 1) >= kPaperEpm.radius &&
                           map.z_at(j) <= 0.5 * kPaperEpm.length;
      EXPECT_EQ(map.IsCellValid(i, j), !touches) << i << " " << j;
      excluded += touches;
    }
  }
  // R = 50.8 mm lies inside column 25 ([50, 52] mm); L/2 = 50.8 mm inside row 25: 26 cells
  EXPECT_EQ(excluded, 26);
}

// ---- files ----------------------------------------------------------------------------------

// A map whose edge ring falls exactly on a node (R = L/2 = 4 steps): that node is NaN, which is
// allowed because only excluded cells use it.
FieldMap CapsuleMapWithRingOnNode() {
  FieldMap map;
  std::string error;
  const double step = kPaperCapsule.radius / 4;
  EXPECT_TRUE(BuildFieldMap(kPaperCapsule, {0.03, 0.03, step}, &map, &error)) << error;
  return map;
}

TEST(FieldMapFile, RoundTripIsBitExact) {
  const FieldMap map = CapsuleMapWithRingOnNode();
  ASSERT_FALSE(map.empty());
  EXPECT_TRUE(std::isnan(map.node(4, 4)[kBz]));  // the edge ring node
  const std::string path = TempPath("roundtrip.fmap");
  const FieldMapIoResult saved = SaveFieldMap(map, path);
  ASSERT_TRUE(saved.ok()) << saved.message;
  EXPECT_FALSE(FileExists(path + ".tmp"));
  FieldMap loaded;
  const FieldMapIoResult result = LoadFieldMap(path, &loaded);
  ASSERT_TRUE(result.ok()) << result.message;
  EXPECT_EQ(loaded.magnet().radius, map.magnet().radius);
  EXPECT_EQ(loaded.magnet().length, map.magnet().length);
  EXPECT_EQ(loaded.magnet().remanence, map.magnet().remanence);
  EXPECT_EQ(loaded.step(), map.step());
  EXPECT_EQ(loaded.n_rho(), map.n_rho());
  EXPECT_EQ(loaded.n_z(), map.n_z());
  ASSERT_EQ(loaded.data().size(), map.data().size());
  EXPECT_EQ(
      std::memcmp(loaded.data().data(), map.data().data(), map.data().size() * sizeof(double)), 0);
  // saving the loaded map reproduces the file byte for byte
  const std::string path2 = TempPath("roundtrip2.fmap");
  ASSERT_TRUE(SaveFieldMap(loaded, path2).ok());
  EXPECT_EQ(ReadAll(path), ReadAll(path2));
  EXPECT_THAT(ReadAll(path), HasSubstr("\nmagnet.radius 0.00555625"));
}

TEST(FieldMapFile, HeaderDescribesMagnetGridUnitsAndVersion) {
  const std::string header = FormatFieldMapHeader(EpmMap());
  EXPECT_EQ(header.rfind("capsim-field-map 1\n", 0), 0u);
  EXPECT_THAT(header, HasSubstr("\nmagnet.remanence 1.48\n"));
  EXPECT_THAT(header, HasSubstr("\ngrid.n_rho 101\n"));
  EXPECT_THAT(header, HasSubstr("\nunits position=m B=T dB=T/m d2B=T/m^2\n"));
  EXPECT_THAT(header, HasSubstr("\ndata float64-le 652864\n"));  // 101 * 101 * 8 * 8
}

class FieldMapBadFile : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = TempPath("good.fmap");
    ASSERT_TRUE(SaveFieldMap(CapsuleMapWithRingOnNode(), path_).ok());
    SplitFile(ReadAll(path_), &header_, &data_);
  }
  // Writes `bytes` to a file and loads it: the map must come back empty.
  FieldMapIoResult Load(const std::string& bytes) {
    const std::string bad = TempPath("bad.fmap");
    WriteAll(bad, bytes);
    FieldMap map;
    const FieldMapIoResult r = LoadFieldMap(bad, &map);
    EXPECT_TRUE(map.empty());
    if (!r.ok()) {
      EXPECT_THAT(r.message, HasSubstr(bad));              // names the file
      EXPECT_EQ(r.message.find('\n'), std::string::npos);  // one line
    }
    return r;
  }
  std::string path_, header_, data_;
};

TEST_F(FieldMapBadFile, MissingFileCannotOpen) {
  FieldMap map;
  const FieldMapIoResult r = LoadFieldMap(TempPath("does_not_exist.fmap"), &map);
  EXPECT_EQ(r.status, FieldMapIoStatus::kCannotOpen);
  EXPECT_TRUE(map.empty());
}

TEST_F(FieldMapBadFile, TruncatedDataIsReported) {
  const FieldMapIoResult r = Load(header_ + data_.substr(0, data_.size() - 3));
  EXPECT_EQ(r.status, FieldMapIoStatus::kTruncated);
  EXPECT_THAT(r.message, HasSubstr("truncated"));
  EXPECT_EQ(Load(header_).status, FieldMapIoStatus::kTruncated);
  EXPECT_EQ(Load(header_.substr(0, header_.size() / 2)).status, FieldMapIoStatus::kTruncated);
}

TEST_F(FieldMapBadFile, EmptyOrForeignFileIsBadHeader) {
  EXPECT_EQ(Load("").status, FieldMapIoStatus::kBadHeader);
  EXPECT_EQ(Load("P6\n640 480\n255\n").status, FieldMapIoStatus::kBadHeader);
}

TEST_F(FieldMapBadFile, OtherVersionIsWrongVersion) {
  std::string h = header_;
  h.replace(0, std::string("capsim-field-map 1").size(), "capsim-field-map 2");
  const FieldMapIoResult r = Load(h + data_);
  EXPECT_EQ(r.status, FieldMapIoStatus::kWrongVersion);
  EXPECT_THAT(r.message, HasSubstr("version 2"));
}

TEST_F(FieldMapBadFile, MalformedHeaderValuesAreBadHeaderNamingTheKey) {
  struct Case {
    const char* key;
    const char* line;
  };
  const Case cases[] = {
      {"magnet.radius", "magnet.radius -0.005"},
      {"magnet.length", "magnet.length abc"},
      {"magnet.remanence", "magnet.remanence 0"},
      {"grid.step", "grid.step nan"},
      {"grid.n_rho", "grid.n_rho 1"},
      {"units", "units position=mm B=T dB=T/m d2B=T/m^2"},
      {"node_layout", "node_layout B_z B_rho"},
      {"data", "data float64-le 12"},
      {"checksum", "checksum crc32 1234"},
  };
  for (const Case& c : cases) {
    const FieldMapIoResult r = Load(ReplaceLine(header_, c.key, c.line) + data_);
    EXPECT_EQ(r.status, FieldMapIoStatus::kBadHeader) << c.line;
    EXPECT_THAT(r.message, HasSubstr(c.key)) << c.line;
  }
  // unknown, duplicate and missing keys
  const std::string first_line_end = "capsim-field-map 1\n";
  EXPECT_EQ(
      Load(first_line_end + "colour blue\n" + header_.substr(first_line_end.size()) + data_).status,
      FieldMapIoStatus::kBadHeader);
  EXPECT_EQ(
      Load(first_line_end + "grid.n_z 7\n" + header_.substr(first_line_end.size()) + data_).status,
      FieldMapIoStatus::kBadHeader);
  const FieldMapIoResult missing = Load(ReplaceLine(header_, "units", "# units removed") + data_);
  EXPECT_EQ(missing.status, FieldMapIoStatus::kBadHeader);
  EXPECT_THAT(missing.message, HasSubstr("missing key \"units\""));
}

TEST_F(FieldMapBadFile, FlippedOrTrailingBytesAreCorrupt) {
  std::string flipped = data_;
  flipped[flipped.size() / 2] ^= 0x10;
  EXPECT_EQ(Load(header_ + flipped).status, FieldMapIoStatus::kCorrupt);
  EXPECT_EQ(Load(header_ + data_ + "x").status, FieldMapIoStatus::kCorrupt);
}

// A NaN planted in a node that valid cells use, with a checksum that matches, is still refused;
// NaN on the edge-ring node (slot of node (4, 4)) is already in the good file and accepted.
TEST_F(FieldMapBadFile, NonFiniteDataInAUsedNodeIsRefused) {
  std::string bad = data_;
  const double nan = std::nan("");
  // node (i, j) = (10, 0) starts at value (j * n_rho + i) * 8; slot 4 is B_z
  const std::size_t offset = (0 * 23 + 10) * kFieldMapNodeStride * sizeof(double);
  std::memcpy(&bad[offset + kBz * sizeof(double)], &nan, sizeof(double));
  const FieldMapIoResult r = Load(ReplaceLine(header_, "checksum", ChecksumLine(bad)) + bad);
  EXPECT_EQ(r.status, FieldMapIoStatus::kNonFiniteData);
  EXPECT_THAT(r.message, HasSubstr("node (10, 0)"));
  // and the untouched file loads
  FieldMap map;
  EXPECT_TRUE(LoadFieldMap(path_, &map).ok());
}

TEST(FieldMapFile, SaveIntoMissingDirectoryFailsWithoutLeavingFiles) {
  const std::string path = TempPath("no_such_dir/map.fmap");
  const FieldMapIoResult r = SaveFieldMap(EpmMap(), path);
  EXPECT_EQ(r.status, FieldMapIoStatus::kWriteFailed);
  EXPECT_FALSE(FileExists(path));
  EXPECT_FALSE(FileExists(path + ".tmp"));
  EXPECT_EQ(SaveFieldMap(FieldMap(), TempPath("empty.fmap")).status,
            FieldMapIoStatus::kWriteFailed);
  EXPECT_FALSE(FileExists(TempPath("empty.fmap")));
}

}  // namespace
}  // namespace capsim::magnetics
