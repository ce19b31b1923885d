// End-to-end tests of `capsim check SCENE [--set k=v ...]`: on every scene of scenes/ it exits 0 and
// prints a summary whose start distance and magnetic force agree with the libraries (loader, URDF
// forward kinematics, wrench model); on bad scenes and bad overrides it exits 2 with one line on
// stderr naming the file, line and key, and nothing on stdout.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/app/cli_runner.h"

#include "controller/kinematic_chain.h"
#include "magnetics/wrench.h"
#include "scene/scene_chain.h"
#include "scene/scene_loader.h"


namespace capsim {
namespace {

namespace fs = std::filesystem;
using ::testing::ContainsRegex;
using ::testing::HasSubstr;

using cli_test::ReadAll;
using cli_test::RunCapsim;
using cli_test::RunResult;
using cli_test::SourcePath;
using cli_test::TempPath;
using cli_test::WriteFile;

// The number printed after `label` in the summary (e.g. "|f| 2.49 N"), or NaN.
double NumberAfter(const std::string& text, const std::string& label) {
  const std::size_t at = text.find(label);
  if (at == std::string::npos) return std::nan("");
  return std::strtod(text.c_str() + at + label.size(), nullptr);
}

// The wrench the summary should report, from the libraries directly.
magnetics::Wrench ExpectedWrench(const sim::Scene& scene, double* distance) {
  const controller::KinematicChain chain = sim::LoadSceneChain(scene);
  const Eigen::Isometry3d X_WE = controller::CalcEpmPose(chain, scene.arm.q0);
  const Eigen::Isometry3d X_WC = scene.capsule.initial.ToIsometry();
  const Eigen::Vector3d p = X_WC * scene.capsule.magnet_offset - X_WE.translation();
  *distance = p.norm();
  magnetics::MagnetPair pair;
  pair.epm = scene.epm;
  pair.capsule = scene.capsule.magnet;
  return magnetics::CalcWrench(scene.magnetics.model, pair, p, X_WE.linear().col(2),
                               X_WC.linear().col(2));
}

// Bad input: exit 2, nothing on stdout, exactly one line on stderr matching `pattern`.
void ExpectUsageError(const std::vector<std::string>& args, const std::string& pattern) {
  std::string cmd;
  for (const auto& a : args) cmd += a + " ";
  const RunResult r = RunCapsim(args);
  EXPECT_EQ(r.exit_code, 2) << cmd << "\n" << r.err;
  EXPECT_EQ(r.out, "") << cmd;
  ASSERT_FALSE(r.err.empty()) << cmd;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "not one line: " << r.err;
  EXPECT_THAT(r.err, ContainsRegex(pattern)) << cmd;
}

TEST(CheckCli, EverySceneChecksAndReportsTheStartDistanceAndForce) {
  int scenes = 0;
  for (const auto& entry : fs::directory_iterator(SourcePath("scenes"))) {
    if (entry.path().extension() != ".yaml") continue;
    ++scenes;
    const std::string file = entry.path().string();
    SCOPED_TRACE(file);
    const RunResult r = RunCapsim({"check", file});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_THAT(r.out, HasSubstr("EPM-capsule distance"));
    EXPECT_THAT(r.out, HasSubstr("magnetic force"));
    EXPECT_THAT(r.out, HasSubstr("magnetic torque"));
    EXPECT_THAT(r.out, HasSubstr("cost       per trial: "));  // steps, wall time, log size, memory
    EXPECT_THAT(r.out, HasSubstr("capsule - floor: "));       // every pair's friction
    // one screen
    EXPECT_LE(std::count(r.out.begin(), r.out.end(), '\n'), 50);
    double distance = 0;
    const magnetics::Wrench w = ExpectedWrench(sim::LoadScene(file), &distance);
    // printed with 4 decimals (m) and 5 significant digits (N): half a unit in the last place
    EXPECT_NEAR(NumberAfter(r.out, "EPM-capsule distance "), distance, 0.5e-4 + 1e-12);
    EXPECT_NEAR(NumberAfter(r.out, "|f| "), w.force.norm(), 0.5e-4 * w.force.norm());
  }
  EXPECT_GE(scenes, 3);
}

// The paper geometry: EPM centre 0.1 m above the capsule, in its mid-plane, where
// docs/magnetics.md gives the finite-finite force at 100 mm: 2.48923 N. The `exact` model
// (3 x 8 grid, within 3e-7) must print it to its 5 digits; `exact-point` (the default) is within
// 0.16 % of it, so 0.2 % bounds it.
TEST(CheckCli, LineSceneStartsInTheEpmMidPlaneAtTheReferenceForce) {
  const RunResult r = RunCapsim({"check", SourcePath("scenes/line.yaml")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("EPM-capsule distance 0.1000 m"));
  EXPECT_NEAR(NumberAfter(r.out, "|f| "), 2.48923, 0.002 * 2.48923);
  const RunResult exact =
      RunCapsim({"check", SourcePath("scenes/line.yaml"), "--set", "magnetics.model=exact"});
  ASSERT_EQ(exact.exit_code, 0) << exact.err;
  EXPECT_NEAR(NumberAfter(exact.out, "|f| "), 2.48923, 0.5e-4 + 1e-9);
}

TEST(CheckCli, OverridesApplyWithTheSameValidation) {
  const RunResult dipole =
      RunCapsim({"check", SourcePath("scenes/line.yaml"), "--set", "magnetics.model=dipole"});
  ASSERT_EQ(dipole.exit_code, 0) << dipole.err;
  EXPECT_THAT(dipole.out, HasSubstr("magnetics  dipole"));
  // the dipole model overestimates the mid-plane force at 100 mm: 3.69421 N (docs/magnetics.md)
  EXPECT_NEAR(NumberAfter(dipole.out, "|f| "), 3.69421, 0.5e-4 * 3.69421);
  // --set before the scene, repeated
  const RunResult two = RunCapsim({"check", "--set", "tether.links=12", "--set",
                                   "capsule.initial.position=[0.2, 0.0, 0.02]",
                                   SourcePath("scenes/line.yaml")});
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_THAT(two.out, HasSubstr("12 links x 50 mm"));
  ExpectUsageError({"check", SourcePath("scenes/line.yaml"), "--set", "tether.linkz=3"},
                   "^capsim: .*line\\.yaml: --set tether\\.linkz=3: tether\\.linkz: unknown key "
                   "\\(did you mean 'tether\\.links'\\?\\)\n$");
  ExpectUsageError({"check", SourcePath("scenes/line.yaml"), "--set", "tether.links=0"},
                   "--set tether\\.links=0: tether\\.links: expected an integer");
  ExpectUsageError({"check", SourcePath("scenes/line.yaml"), "--set", "tether.links"},
                   "--set tether\\.links: expected key\\.path=value");
}

TEST(CheckCli, BadScenesExitTwoWithOneLineAndNoOutput) {
  const std::string arm = "arm:\n  urdf: " + SourcePath("urdf/rv6sdl.urdf") +
                          "\n  q0: [0.3, 0.7, 1.9, 0.0, 0.5, 1.9]\n";
  ExpectUsageError({"check", WriteFile("malformed.yaml", arm + "tether: {links: 3\n")},
                   "malformed\\.yaml:[0-9]+:[0-9]+: malformed YAML");
  ExpectUsageError({"check", WriteFile("typo.yaml", arm + "capsule:\n  mas: 0.01\n")},
                   "typo\\.yaml:5:3: capsule\\.mas: unknown key \\(did you mean 'capsule\\.mass'\\?\\)");
  ExpectUsageError({"check", WriteFile("negative.yaml", arm + "capsule:\n  mass: -1\n")},
                   "negative\\.yaml:5:[0-9]+: capsule\\.mass: expected a finite number in \\(0, 100\\]");
  ExpectUsageError({"check", WriteFile("links.yaml", arm + "tether:\n  links: 0\n")},
                   "links\\.yaml:5:[0-9]+: tether\\.links: expected an integer");
  ExpectUsageError({"check", WriteFile("nan.yaml", arm + "physics:\n  dt: .nan\n")},
                   "nan\\.yaml:5:[0-9]+: physics\\.dt: expected a finite number");
  ExpectUsageError({"check", WriteFile("nourdf.yaml", "arm:\n  urdf: gone.urdf\n  q0: [0, 0, 0, 0, 0, 0]\n")},
                   "nourdf\\.yaml:2:[0-9]+: arm\\.urdf: the arm's URDF not found");
  ExpectUsageError({"check", WriteFile("nomesh.yaml", arm + "tether:\n  mesh: gone.obj\n")},
                   "nomesh\\.yaml:5:[0-9]+: tether\\.mesh: the tether link's mesh not found");
  ExpectUsageError({"check", TempPath("does_not_exist.yaml")}, "cannot read the scene file");
  // a value quoted in the message that holds line breaks stays on one line (escaped)
  ExpectUsageError({"check", WriteFile("multiline.yaml", arm + "trajectory:\n  type: |\n    x\n    y\n")},
                   "trajectory\\.type: expected line, sine or polyline, got 'x\\\\ny\\\\n'");
  ExpectUsageError({"check", SourcePath("scenes/line.yaml"), "--set", "arm.urdf=\"a\\nb\""},
                   "the arm's URDF not found: .*a\\\\nb");
  // an EPM that starts on top of the capsule: the model cannot be evaluated there
  ExpectUsageError({"check", SourcePath("scenes/line.yaml"), "--set",
                    "capsule.initial.position=[0.2, 0.0, 0.12]", "--set", "tether.anchor_fixed=false",
                    "--set", "barriers=[]", "--set", "tether.anchor.position=[-0.2, 0, 0.12]"},
                   "arm\\.q0: the capsule magnet starts inside the EPM");
}

}  // namespace
}  // namespace capsim
