// Pins what the shipped scenes compute, so that a refactor can be proven bit-identical: short runs
// of the line, sine (truth-noise and sensors localization) and drag scenes and one small sweep,
// each reduced to the final state hash and a hash of every byte of log.csv. A change of any number
// in any step of these runs changes a pin.
//
// A pin changes only on purpose, when the physics or the controller changes what it computes; the
// commit that changes it says why. The runs use glibc's baseline (SSE2) libm: glibc picks its
// transcendental functions by CPU (FMA and AVX2 variants differ in the last bit), so without this
// the pins would hold on one processor model only.
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/app/cli_runner.h"

namespace capsim::cli_test {
namespace {

namespace fs = std::filesystem;

std::uint64_t Fnv1a(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

std::string Hex(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

struct Pin {
  std::string state_hash;
  std::string log_hash;
};

class StatePin : public ::testing::Test {
 protected:
  void SetUp() override { setenv("GLIBC_TUNABLES", "glibc.cpu.hwcaps=-AVX2,-FMA,-FMA4,-AVX", 1); }

  // Runs `capsim run SCENE` with `sets` into a fresh folder; returns its state and log hashes.
  Pin RunScene(const std::string& scene, const std::vector<std::string>& sets) {
    const std::string out = TempPath("pin_" + fs::path(scene).stem().string());
    fs::remove_all(out);
    std::vector<std::string> args = {"run", SourcePath(scene), "--out", out};
    for (const auto& s : sets) {
      args.push_back("--set");
      args.push_back(s);
    }
    const RunResult r = RunCapsim(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const auto summary = nlohmann::json::parse(ReadAll(out + "/summary.json"));
    Pin pin{summary.at("state_hash").get<std::string>(), Hex(Fnv1a(ReadAll(out + "/log.csv")))};
    fs::remove_all(out);
    return pin;
  }
};

// The closed-loop scenes run 10 s: past the start-up transient, so the metrics and the
// controller's every branch (trajectory, Jacobian, IK, noise) enter the hashes.
TEST_F(StatePin, Line) {
  const Pin p = RunScene("scenes/line.yaml", {"run.duration=10", "run.trials=1", "expect={}"});
  EXPECT_EQ(p.state_hash, "2a4456ae5d5cddb4");
  EXPECT_EQ(p.log_hash, "6993b31ae500c279");
}

TEST_F(StatePin, Sine) {
  const Pin p = RunScene("scenes/sine.yaml", {"run.duration=10", "run.trials=1", "expect={}"});
  EXPECT_EQ(p.state_hash, "d295654cff54d40a");
  EXPECT_EQ(p.log_hash, "f3ce1b905db71c78");
}

TEST_F(StatePin, SineOnTheSimulatedSensors) {
  const Pin p = RunScene("scenes/sine.yaml", {"run.duration=6", "run.trials=1", "expect={}",
                                              "localization.mode=sensors"});
  EXPECT_EQ(p.state_hash, "42f082787c6df4a4");
  EXPECT_EQ(p.log_hash, "8890412dd78694c9");
}

TEST_F(StatePin, Drag) {
  const Pin p = RunScene("scenes/drag.yaml", {"run.duration=4"});
  EXPECT_EQ(p.state_hash, "a1e2a6d631273c40");
  EXPECT_EQ(p.log_hash, "9f7285b44e3f6229");
}

// A sweep of two stiffnesses x two trials of the sine: the sweep's own plan (order, seeds,
// overrides) and each run.
TEST_F(StatePin, Sweep) {
  const std::string out = TempPath("pin_sweep");
  fs::remove_all(out);
  const RunResult r = RunCapsim({"sweep", SourcePath("scenes/sine.yaml"), "--out", out, "--set",
                                 "run.duration=2", "--set", "expect={}", "--set",
                                 "tether.bending_stiffness=1e-5,1e-3", "--trials", "2", "--jobs", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string hashes;
  for (int i = 0; i < 4; ++i) {
    const std::string run = out + "/runs/" + std::to_string(i);
    hashes += nlohmann::json::parse(ReadAll(run + "/summary.json")).at("state_hash").get<std::string>();
    hashes += Hex(Fnv1a(ReadAll(run + "/log.csv")));
  }
  fs::remove_all(out);
  EXPECT_EQ(Hex(Fnv1a(hashes)), "8c864e663398f305");
}

}  // namespace
}  // namespace capsim::cli_test
