// End-to-end tests of the field calculator (capsim field | wrench | jacobian | map build): the
// binary's JSON must reproduce the library bit for bit (17 significant digits round-trip binary64),
// and every kind of bad input must give exit code 2, one line on stderr naming the argument, and
// nothing on stdout or on disk.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/app/cli_runner.h"
#include "magnetics/cylinder_field.h"
#include "magnetics/dipole_field.h"
#include "magnetics/field_map.h"
#include "magnetics/field_map_error.h"
#include "magnetics/field_map_io.h"
#include "magnetics/wrench.h"

namespace capsim {
namespace {

namespace mag = capsim::magnetics;
using ::testing::HasSubstr;
using ::testing::MatchesRegex;

using cli_test::ReadAll;
using cli_test::RunCapsim;
using cli_test::RunResult;
using cli_test::TempPath;

bool FileExists(const std::string& path) { return access(path.c_str(), F_OK) == 0; }

// Runs and parses stdout, asserting success.
nlohmann::json RunJson(const std::vector<std::string>& args) {
  const RunResult r = RunCapsim(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  if (r.exit_code != 0) return nlohmann::json();
  return nlohmann::json::parse(r.out);
}

Eigen::Vector3d Vec3(const nlohmann::json& j) {
  EXPECT_EQ(j.size(), 3u);
  return Eigen::Vector3d(j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>());
}

// Bit-exact: %.17g text parses back to the very double the library returned.
void ExpectBitEqual(const Eigen::Vector3d& got, const Eigen::Vector3d& want) {
  for (int k = 0; k < 3; ++k) EXPECT_EQ(got[k], want[k]) << "component " << k;
}

// Bad input: exit 2, nothing on stdout, exactly one line on stderr that names `argument`.
void ExpectUsageError(const std::vector<std::string>& args, const std::string& argument) {
  std::string cmd;
  for (const auto& a : args) cmd += a + " ";
  const RunResult r = RunCapsim(args);
  EXPECT_EQ(r.exit_code, 2) << cmd << "\n" << r.err;
  EXPECT_EQ(r.out, "") << cmd;
  EXPECT_THAT(r.err, HasSubstr(argument)) << cmd;
  EXPECT_THAT(r.err, MatchesRegex("capsim: [^\n]+\n")) << cmd;  // one line
}

// ---- results match the library ------------------------------------------------------------

TEST(FieldCli, ExactFieldMatchesLibraryBitForBit) {
  const Eigen::Vector3d p(0.0123, -0.0456, 0.0789);
  const auto j =
      RunJson({"field", "--model", "exact", "--magnet", "epm", "--at", "0.0123,-0.0456,0.0789"});
  ExpectBitEqual(Vec3(j.at("B")), mag::CalcCylinderField(mag::kPaperEpm, p));
  // the default model is exact and the default magnet the EPM
  ExpectBitEqual(Vec3(RunJson({"field", "--at", "0.0123,-0.0456,0.0789"}).at("B")),
                 mag::CalcCylinderField(mag::kPaperEpm, p));
  const auto jc = RunJson({"field", "--magnet", "capsule", "--at", "0.0123,-0.0456,0.0789"});
  ExpectBitEqual(Vec3(jc.at("B")), mag::CalcCylinderField(mag::kPaperCapsule, p));
  const auto jr = RunJson({"field", "--radius", "0.01", "--length", "0.03", "--remanence", "-1.2",
                           "--at", "0.0123,-0.0456,0.0789"});
  ExpectBitEqual(Vec3(jr.at("B")), mag::CalcCylinderField({0.01, 0.03, -1.2}, p));
}

TEST(FieldCli, PrintsSeventeenSignificantDigits) {
  const RunResult r = RunCapsim({"field", "--at", "0,0,0.1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // {"B": [0, 0, 0.xxxxxxxxxxxxxxxxx]}: the axial component with 17 significant digits
  EXPECT_THAT(r.out, MatchesRegex("\\{\"B\": \\[0, 0, 0\\.[0-9]{17}\\]\\}\n")) << r.out;
}

TEST(FieldCli, DipoleFieldMatchesLibrary) {
  const Eigen::Vector3d p(0.05, 0.02, -0.12);
  const auto j = RunJson({"field", "--model", "dipole", "--at", "0.05,0.02,-0.12"});
  const Eigen::Vector3d m(0, 0, mag::DipoleMomentMagnitude(mag::kPaperEpm));
  ExpectBitEqual(Vec3(j.at("B")), mag::CalcDipoleField(m, p));
}

TEST(FieldCli, MapBuildWritesALoadableMapAndReportsItsError) {
  const std::string path = TempPath("epm.fmap");
  std::remove(path.c_str());
  const auto s = RunJson({"map", "build", "--magnet", "epm", "--rho-max", "0.15", "--z-max", "0.15",
                          "--step", "0.003", "--out", path});
  ASSERT_FALSE(s.is_null());
  EXPECT_TRUE(FileExists(path));
  EXPECT_FALSE(FileExists(path + ".tmp"));
  EXPECT_EQ(s.at("file").get<std::string>(), path);
  EXPECT_EQ(s.at("format").get<std::string>(), "capsim-field-map 1");
  EXPECT_EQ(s.at("grid").at("n_rho").get<int>(), 51);
  EXPECT_EQ(s.at("magnet").at("radius").get<double>(), mag::kPaperEpm.radius);
  const auto& err = s.at("interpolation_error");
  const double max_all = err.at("all_valid_cells").at("max_relative").get<double>();
  const double max_clear = err.at("clear_of_side_wall").at("max_relative").get<double>();
  EXPECT_GT(err.at("clear_of_side_wall").at("samples").get<long long>(), 10000);
  EXPECT_GT(max_clear, 0);
  EXPECT_LE(max_clear, max_all);  // a subset of the same samples
  EXPECT_EQ(err.at("clear_of_side_wall").at("clearance").get<double>(), 0.006);  // 2 steps

  // the map the binary wrote, read by the library, answers exactly what `field --model map` prints
  mag::FieldMap map;
  const mag::FieldMapIoResult io = mag::LoadFieldMap(path, &map);
  ASSERT_TRUE(io.ok()) << io.message;
  const Eigen::Vector3d p(-0.031, 0.064, -0.0871);
  Eigen::Vector3d B;
  ASSERT_EQ(map.Lookup(p, &B), mag::FieldMapStatus::kOk);
  const auto j =
      RunJson({"field", "--model", "map", "--map", path, "--at", "-0.031,0.064,-0.0871"});
  ExpectBitEqual(Vec3(j.at("B")), B);
  // and it is close to the exact field, within the error the summary reported
  const Eigen::Vector3d exact = mag::CalcCylinderField(mag::kPaperEpm, p);
  EXPECT_LE((B - exact).norm() / exact.norm(), max_all);
}

TEST(FieldCli, MapErrorTableMatchesLibraryAndFallsWithStep) {
  const auto j = RunJson({"map", "error", "--magnet", "capsule", "--rho-max", "0.03", "--z-max",
                          "0.03", "--steps", "0.002,0.001", "--clearance", "0.003"});
  ASSERT_FALSE(j.is_null());
  const std::vector<mag::FieldMapErrorReport> want = mag::MeasureFieldMapErrorVsStep(
      mag::kPaperCapsule, {0.03, 0.03, 0}, {0.002, 0.001}, {3, 0.003});
  const auto& rows = j.at("by_step");
  ASSERT_EQ(rows.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(rows.at(k).at("step").get<double>(), want[k].step);
    EXPECT_EQ(rows.at(k).at("error").at("max_relative").get<double>(), want[k].max_relative_error);
    EXPECT_EQ(rows.at(k).at("error").at("rms_relative").get<double>(), want[k].rms_relative_error);
  }
  EXPECT_LT(want[1].max_relative_error, want[0].max_relative_error / 8);  // h^4: ~16x
  ExpectUsageError({"map", "error", "--magnet", "epm", "--rho-max", "0.1", "--z-max", "0.1",
                    "--steps", "0.01,-0.002"},
                   "--steps");
}

TEST(FieldCli, WrenchMatchesLibraryForEveryModel) {
  const Eigen::Vector3d p(0.021, -0.013, -0.094);
  const Eigen::Vector3d ma(0.1, 0.2, -2.0), mc(1.0, 0.3, 0.05);
  for (const char* model : {"dipole", "exact-point", "exact"}) {
    const auto j = RunJson({"wrench", "--model", model, "--p", "0.021,-0.013,-0.094", "--ma",
                            "0.1,0.2,-2", "--mc", "1,0.3,0.05"});
    mag::WrenchModel m;
    ASSERT_TRUE(mag::ParseWrenchModel(model, &m));
    const mag::Wrench w = mag::CalcWrench(m, mag::MagnetPair(), p, ma / ma.norm(), mc / mc.norm());
    ExpectBitEqual(Vec3(j.at("force")), w.force);
    ExpectBitEqual(Vec3(j.at("torque")), w.torque);
  }
  // custom magnets and grid
  mag::MagnetPair pair;
  pair.epm = {0.03, 0.05, 1.3};
  pair.capsule = {0.004, 0.008, 1.2};
  pair.exact_axial_nodes = 4;
  pair.exact_azimuthal_nodes = 12;
  const auto j = RunJson({"wrench", "--model", "exact", "--p", "0.021,-0.013,-0.094", "--ma",
                          "0.1,0.2,-2", "--mc", "1,0.3,0.05", "--epm", "0.03,0.05,1.3", "--capsule",
                          "0.004,0.008,1.2", "--exact-grid", "4,12"});
  const mag::Wrench w =
      mag::CalcWrench(mag::WrenchModel::kExact, pair, p, ma / ma.norm(), mc / mc.norm());
  ExpectBitEqual(Vec3(j.at("force")), w.force);
  ExpectBitEqual(Vec3(j.at("torque")), w.torque);
}

TEST(FieldCli, JacobianMatchesLibrary) {
  const Eigen::Vector3d p(0.03, 0.01, -0.11);
  const Eigen::Vector3d ma(0, 0, 1), mc(0.6, 0.8, 0);
  for (const char* model : {"dipole", "exact-point"}) {
    const auto j = RunJson({"jacobian", "--model", model, "--p", "0.03,0.01,-0.11", "--ma", "0,0,1",
                            "--mc", "0.6,0.8,0"});
    mag::WrenchModel m;
    ASSERT_TRUE(mag::ParseWrenchModel(model, &m));
    mag::Wrench w;
    mag::WrenchJacobian J;
    ASSERT_TRUE(mag::CalcWrenchAndJacobian(m, mag::MagnetPair(), p, ma, mc / mc.norm(), &w, &J));
    const auto& JF = j.at("JF");
    ASSERT_EQ(JF.size(), 6u);
    for (int r = 0; r < 6; ++r) {
      ASSERT_EQ(JF.at(r).size(), 9u);
      for (int c = 0; c < 9; ++c) EXPECT_EQ(JF.at(r).at(c).get<double>(), J(r, c)) << r << c;
    }
  }
}

// ---- bad input ------------------------------------------------------------------------------

TEST(FieldCli, RejectsMalformedOrNonFinitePoints) {
  ExpectUsageError({"field", "--at", "0,0"}, "--at");
  ExpectUsageError({"field", "--at", "0,0,0,1"}, "--at");
  ExpectUsageError({"field", "--at", "a,b,c"}, "--at");
  ExpectUsageError({"field", "--at", "0.1,,0"}, "--at");
  ExpectUsageError({"field", "--at", "nan,0,0.1"}, "--at");
  ExpectUsageError({"field", "--at", "0,inf,0.1"}, "--at");
  ExpectUsageError({"field", "--at", "1e999,0,0.1"}, "--at");
  ExpectUsageError({"field"}, "--at");  // required
}

TEST(FieldCli, RejectsBadMagnetsAndModels) {
  ExpectUsageError(
      {"field", "--radius", "-0.01", "--length", "0.02", "--remanence", "1.4", "--at", "0,0,0.1"},
      "--radius");
  ExpectUsageError(
      {"field", "--radius", "0.01", "--length", "0", "--remanence", "1.4", "--at", "0,0,0.1"},
      "--length");
  ExpectUsageError({"field", "--radius", "0.01", "--length", "0.02", "--at", "0,0,0.1"},
                   "--remanence");
  ExpectUsageError({"field", "--magnet", "moon", "--at", "0,0,0.1"}, "--magnet");
  ExpectUsageError({"field", "--magnet", "epm", "--radius", "0.01", "--at", "0,0,0.1"}, "--magnet");
  ExpectUsageError({"field", "--model", "quadrupole", "--at", "0,0,0.1"}, "--model");
  ExpectUsageError({"field", "--model", "dipole", "--at", "0,0,0"}, "--at");
}

TEST(FieldCli, RejectsAPointOnTheEdgeRing) {
  // EPM: R = L/2 = 0.0508 m, so (R, 0, L/2) is on the ring; any azimuth, either face
  ExpectUsageError({"field", "--at", "0.0508,0,0.0508"}, "--at");
  ExpectUsageError({"field", "--at", "0,-0.0508,-0.0508"}, "--at");
  ExpectUsageError({"wrench", "--model", "exact-point", "--p", "0.0508,0,0.0508", "--ma", "0,0,1",
                    "--mc", "0,0,1"},
                   "--p");
}

TEST(FieldCli, RejectsBadMapFiles) {
  const std::string good = TempPath("small.fmap");
  const RunResult built = RunCapsim({"map", "build", "--magnet", "capsule", "--rho-max", "0.02",
                                     "--z-max", "0.02", "--step", "0.002", "--out", good});
  ASSERT_EQ(built.exit_code, 0) << built.err;
  ExpectUsageError({"field", "--model", "map", "--at", "0,0,0.01"}, "--map");
  ExpectUsageError(
      {"field", "--model", "map", "--map", TempPath("missing.fmap"), "--at", "0,0,0.01"}, "--map");
  const std::string bytes = ReadAll(good);
  const std::string truncated = TempPath("truncated.fmap");
  {
    std::ofstream out(truncated, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() - 100));
  }
  ExpectUsageError({"field", "--model", "map", "--map", truncated, "--at", "0,0,0.01"},
                   "truncated");
  const std::string text = TempPath("text.fmap");
  { std::ofstream(text) << "hello\n"; }
  ExpectUsageError({"field", "--model", "map", "--map", text, "--at", "0,0,0.01"}, "--map");
  // a good map, but the point is off its grid, or on the side wall where it does not interpolate
  ExpectUsageError({"field", "--model", "map", "--map", good, "--at", "0,0,0.05"}, "--at");
  ExpectUsageError({"field", "--model", "map", "--map", good, "--at", "0.00555625,0,0"}, "--at");
  ExpectUsageError(
      {"field", "--model", "map", "--map", good, "--magnet", "epm", "--at", "0,0,0.01"},
      "--magnet");
}

TEST(FieldCli, RejectsBadWrenchInput) {
  const std::vector<std::string> ok_tail = {"--ma", "0,0,1", "--mc", "0,0,1"};
  auto with = [](std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  ExpectUsageError(with({"wrench", "--p", "0,0,0"}, ok_tail), "--p");  // coincident centres
  ExpectUsageError(with({"wrench", "--p", "0,0,-0.1,2"}, ok_tail), "--p");
  ExpectUsageError({"wrench", "--p", "0,0,-0.1", "--ma", "0,0,0", "--mc", "0,0,1"}, "--ma");
  ExpectUsageError({"wrench", "--p", "0,0,-0.1", "--ma", "0,0,1", "--mc", "nan,0,1"}, "--mc");
  ExpectUsageError(with({"wrench", "--p", "0,0,-0.1", "--epm", "0.05,-0.1,1.48"}, ok_tail),
                   "--epm");
  ExpectUsageError(with({"wrench", "--p", "0,0,-0.1", "--capsule", "0.005,0.01"}, ok_tail),
                   "--capsule");
  ExpectUsageError(with({"wrench", "--model", "magic", "--p", "0,0,-0.1"}, ok_tail), "--model");
  ExpectUsageError(with({"wrench", "--p", "0,0,-0.1", "--exact-grid", "0,8"}, ok_tail),
                   "--exact-grid");
  ExpectUsageError(with({"jacobian", "--model", "exact", "--p", "0,0,-0.1"}, ok_tail), "--model");
  ExpectUsageError(with({"jacobian", "--p", "0,0,0"}, ok_tail), "--p");
  ExpectUsageError({"wrench", "--p", "0,0,-0.1", "--mc", "0,0,1"}, "--ma");  // required
}

TEST(FieldCli, RejectsBadMapBuildInputLeavingNoFile) {
  const std::string out = TempPath("never.fmap");
  std::remove(out.c_str());
  const std::vector<std::string> base = {"map", "build", "--magnet", "epm"};
  auto args = [&](const std::string& rho, const std::string& z, const std::string& step,
                  const std::string& file) {
    std::vector<std::string> a = base;
    for (const std::string& s : {std::string("--rho-max"), rho, std::string("--z-max"), z,
                                 std::string("--step"), step, std::string("--out"), file}) {
      a.push_back(s);
    }
    return a;
  };
  ExpectUsageError(args("0.1", "0.1", "-0.001", out), "--step");
  ExpectUsageError(args("0.1", "0.1", "0", out), "--step");
  ExpectUsageError(args("-0.1", "0.1", "0.001", out), "--rho-max");
  ExpectUsageError(args("0.1", "abc", "0.001", out), "--z-max");
  ExpectUsageError(args("10", "10", "1e-5", out), "--step");  // too many nodes
  EXPECT_FALSE(FileExists(out));
  const std::string in_missing_dir = TempPath("no_such_dir/map.fmap");
  ExpectUsageError(args("0.1", "0.1", "0.01", in_missing_dir), "--out");
  EXPECT_FALSE(FileExists(in_missing_dir));
  EXPECT_FALSE(FileExists(in_missing_dir + ".tmp"));
}

}  // namespace
}  // namespace capsim
