// End-to-end tests of `capsim sweep` on short open-loop drag runs (run.duration 0.1 s):
// --jobs 1 and 2 give the same sweep.csv, equal to the same runs made one by one with `capsim run`;
// a sweep killed with SIGKILL and started again equals an uninterrupted one; a failing run is
// recorded and the sweep goes on (then exits 1); a closed-loop run missing an `expect:` bound is
// "expect-failed"; bad input exits 2 before any run; shards merge into the full sweep, shards of
// different sweeps or a missing shard do not.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sweep/sweep_runner.h"

extern char** environ;

namespace capsim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

std::string Temp(const std::string& name) {
  const std::string p = ::testing::TempDir() + "capsim_sweep_" + std::to_string(getpid()) + "_" + name;
  fs::remove_all(p);
  return p;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string Exe() { return std::string(CAPSIM_BINARY_DIR) + "/capsim"; }
std::string Drag() { return std::string(CAPSIM_SOURCE_DIR) + "/scenes/drag.yaml"; }

pid_t Spawn(const std::vector<std::string>& args, const std::string& out, const std::string& err) {
  std::vector<char*> argv;
  const std::string exe = Exe();
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

RunResult Capsim(const std::vector<std::string>& args) {
  static int n = 0;
  const std::string out = Temp("stdout" + std::to_string(n)), err = Temp("stderr" + std::to_string(n++));
  const pid_t pid = Spawn(args, out, err);
  int status = 0;
  waitpid(pid, &status, 0);
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = ReadAll(out);
  r.err = ReadAll(err);
  return r;
}

// sweep.csv without the timing columns, rows sorted: what must not depend on --jobs or resumption.
std::vector<std::vector<std::string>> Comparable(const std::string& dir) {
  auto csv = sim::ReadSweepCsv(dir + "/sweep.csv");
  std::vector<std::vector<std::string>> out;
  for (const auto& row : csv) {
    std::vector<std::string> r;
    for (size_t c = 0; c < row.size(); ++c)
      if (!sim::IsTimingColumn(csv[0][c])) r.push_back(row[c]);
    out.push_back(r);
  }
  std::sort(out.begin() + 1, out.end());
  return out;
}

size_t Column(const std::vector<std::vector<std::string>>& csv, const std::string& name) {
  const auto it = std::find(csv[0].begin(), csv[0].end(), name);
  EXPECT_NE(it, csv[0].end()) << name;
  return it - csv[0].begin();
}

// 2 x 2 runs of 0.1 s: tether stiffness and capsule friction.
std::vector<std::string> SweepArgs(const std::string& out) {
  return {"sweep", Drag(), "--out", out, "--set", "run.duration=0.1",
          "--set", "tether.bending_stiffness=1e-4,1e-3", "--set", "capsule.friction=0.2:0.4:2"};
}

TEST(SweepCli, SameCsvWithOneOrTwoJobsAndEqualToSingleRuns) {
  const std::string a = Temp("j1"), b = Temp("j2");
  auto args1 = SweepArgs(a), args2 = SweepArgs(b);
  args1.insert(args1.end(), {"--jobs", "1"});
  args2.insert(args2.end(), {"--jobs", "2"});
  const RunResult r1 = Capsim(args1), r2 = Capsim(args2);
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const auto c1 = Comparable(a), c2 = Comparable(b);
  ASSERT_EQ(c1.size(), 5u);  // header + 4 runs
  EXPECT_EQ(c1, c2);
  // every row equals `capsim run` with the same overrides and seed: its state hash and steps
  const auto csv = sim::ReadSweepCsv(a + "/sweep.csv");
  const size_t hash = Column(csv, "state_hash"), st = Column(csv, "status"),
               stiff = Column(csv, "tether.bending_stiffness"), fr = Column(csv, "capsule.friction"),
               seed = Column(csv, "seed");
  std::vector<std::string> stiffness_seen;
  for (size_t r = 1; r < csv.size(); ++r) {
    EXPECT_EQ(csv[r][st], "ok");
    const std::string one = Temp("one" + std::to_string(r));
    const RunResult single = Capsim({"run", Drag(), "--out", one, "--seed", csv[r][seed], "--set",
                                     "run.duration=0.1", "--set", "tether.bending_stiffness=" + csv[r][stiff],
                                     "--set", "capsule.friction=" + csv[r][fr]});
    ASSERT_EQ(single.exit_code, 0) << single.err;
    const auto j = nlohmann::json::parse(ReadAll(one + "/summary.json"));
    EXPECT_EQ(j["state_hash"].get<std::string>(), csv[r][hash]);
    // and every other summary figure but the timing ones, as the sweep writes it (numbers as JSON)
    int compared = 0;
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (sim::IsTimingColumn(it.key()) || it.key() == "status" || it.key() == "seed" ||
          it.value().is_object()) {
        continue;
      }
      const std::string cell = it.value().is_string() ? it.value().get<std::string>() : it.value().dump();
      EXPECT_EQ(csv[r][Column(csv, it.key())], cell) << it.key();
      ++compared;
    }
    EXPECT_GE(compared, 5);
    stiffness_seen.push_back(csv[r][stiff]);
  }
  // first --set varies slowest
  EXPECT_EQ(stiffness_seen, (std::vector<std::string>{"1e-4", "1e-4", "1e-3", "1e-3"}));
  // distinct settings really change the run (else the comparison above proves little)
  EXPECT_NE(csv[1][hash], csv[3][hash]);
}

TEST(SweepCli, TrialsGetDistinctSeeds) {
  const std::string a = Temp("trials");
  const RunResult r = Capsim({"sweep", Drag(), "--out", a, "--set", "run.duration=0.05", "--trials", "3"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto csv = sim::ReadSweepCsv(a + "/sweep.csv");
  ASSERT_EQ(csv.size(), 4u);
  const size_t seed = Column(csv, "seed"), trial = Column(csv, "trial");
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(csv[k + 1][trial], std::to_string(k));
    EXPECT_EQ(csv[k + 1][seed], std::to_string(1 + k));  // drag.yaml run.seed = 1
  }
}

TEST(SweepCli, KilledAndResumedEqualsUninterrupted) {
  const std::string full = Temp("full"), killed = Temp("killed");
  auto args = [](const std::string& out) {
    return std::vector<std::string>{"sweep", Drag(), "--out", out, "--jobs", "1", "--set",
                                    "run.duration=0.1", "--set", "capsule.friction=0.1:0.6:6"};
  };
  ASSERT_EQ(Capsim(args(full)).exit_code, 0);
  const pid_t pid = Spawn(args(killed), Temp("k.out"), Temp("k.err"));
  // kill as soon as the first run is complete (the others pending or half-written)
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(killed + "/runs/0/summary.json") && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the sweep finished before it was killed";
  int complete = 0;
  for (int i = 0; i < 6; ++i) complete += fs::exists(killed + "/runs/" + std::to_string(i) + "/summary.json");
  EXPECT_GE(complete, 1);
  EXPECT_LT(complete, 6);
  const RunResult resumed = Capsim(args(killed));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_THAT(resumed.out, HasSubstr("already complete"));
  EXPECT_THAT(resumed.out, HasSubstr("6 runs (" + std::to_string(complete) + " already complete): 6 ok"));
  EXPECT_EQ(Comparable(killed), Comparable(full));
}

TEST(SweepCli, FailingRunIsRecordedAndTheSweepGoesOn) {
  const std::string a = Temp("fail");
  // A value the loader accepts but whose run stops: a near-massless capsule under the EPM's pull
  // reaches the world's blow-up speed within the first steps with Bullet's contact rows (the soft
  // contacts of the scene hold even that).
  const RunResult r = Capsim({"sweep", Drag(), "--out", a, "--set", "run.duration=0.1", "--set",
                              "physics.contact=bullet", "--set", "capsule.mass=0.012,1e-7", "--jobs", "2"});
  // every run made and recorded, then exit 1: not all ok
  ASSERT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("1 of 2 runs not ok"));
  const auto csv = sim::ReadSweepCsv(a + "/sweep.csv");
  ASSERT_EQ(csv.size(), 3u);
  const size_t st = Column(csv, "status"), msg = Column(csv, "message");
  EXPECT_EQ(csv[1][st], "ok");
  EXPECT_NE(csv[2][st], "ok");
  EXPECT_FALSE(csv[2][msg].empty());
  EXPECT_THAT(r.out, HasSubstr("1 ok"));
}

// A closed-loop run that ends normally but misses a scene `expect:` bound is "expect-failed",
// with the bound in the message, the same bound `capsim run` names; it counts as not ok.
TEST(SweepCli, ExpectBoundFailureIsItsOwnStatus) {
  const std::string a = Temp("expect");
  const std::string sine = std::string(CAPSIM_SOURCE_DIR) + "/scenes/sine.yaml";
  const std::vector<std::string> fixed = {"--set", "tether.links=10", "--set",
                                          "expect={simulated_time_s: {max: 0.15}}"};
  std::vector<std::string> args = {"sweep", sine, "--out", a, "--set", "run.duration=0.1,0.2"};
  args.insert(args.end(), fixed.begin(), fixed.end());
  const RunResult r = Capsim(args);
  ASSERT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.out, HasSubstr("1 ok, 0 failed, 1 expect-failed, 0 error"));
  const auto csv = sim::ReadSweepCsv(a + "/sweep.csv");
  ASSERT_EQ(csv.size(), 3u);
  const size_t st = Column(csv, "status"), msg = Column(csv, "message");
  EXPECT_EQ(csv[1][st], "ok");
  EXPECT_EQ(csv[1][msg], "");
  EXPECT_EQ(csv[2][st], "expect-failed");
  EXPECT_THAT(csv[2][msg], HasSubstr("expect.simulated_time_s: 0.2 > max 0.15"));
  // resuming re-judges complete runs the same way
  const RunResult again = Capsim(args);
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_THAT(again.out, HasSubstr("(2 already complete): 1 ok, 0 failed, 1 expect-failed"));
  // `capsim run` of that run fails the same bound
  const std::string one = Temp("expect_one");
  std::vector<std::string> run = {"run", sine, "--out", one, "--trials", "1", "--set",
                                  "run.duration=0.2"};
  run.insert(run.end(), fixed.begin(), fixed.end());
  const RunResult single = Capsim(run);
  EXPECT_EQ(single.exit_code, 1);
  EXPECT_THAT(single.err, HasSubstr("expect.simulated_time_s: 0.2 > max 0.15"));
}

TEST(SweepCli, BadInputExitsTwoBeforeAnyRun) {
  const std::vector<std::vector<std::string>> bad = {
      {"--set", "tether.no_such_key=1,2"},           // unknown key
      {"--set", "tether.bending_stiffness="},        // empty value list
      {"--set", "tether.bending_stiffness=1,,2"},    // empty value
      {"--set", "tether.bending_stiffness=1:2"},     // malformed range
      {"--set", "tether.bending_stiffness=1:2:x"},   // malformed range
      {"--set", "tether.bending_stiffness=log:0:1:3"},  // log range through 0
      {"--set", "capsule.mass=0.01,-1"},             // second value out of range
      {"--set", "run.duration=0.1", "--shard", "4/4"},  // shard index out of range
      {"--set", "run.duration=0.1", "--shard", "1"},    // malformed shard
  };
  for (const auto& extra : bad) {
    const std::string a = Temp("bad");
    std::vector<std::string> args = {"sweep", Drag(), "--out", a};
    args.insert(args.end(), extra.begin(), extra.end());
    const RunResult r = Capsim(args);
    EXPECT_EQ(r.exit_code, 2) << extra.back();
    EXPECT_EQ(r.out, "") << extra.back();
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(a)) << extra.back();
  }
  // a different sweep in the same folder
  const std::string a = Temp("other");
  ASSERT_EQ(Capsim({"sweep", Drag(), "--out", a, "--set", "run.duration=0.05"}).exit_code, 0);
  const RunResult r = Capsim({"sweep", Drag(), "--out", a, "--set", "run.duration=0.06"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("different sweep"));
}

TEST(SweepCli, ShardsMergeIntoTheFullSweep) {
  const std::string full = Temp("mfull"), s0 = Temp("s0"), s1 = Temp("s1"), s2 = Temp("s2"),
                    merged = Temp("merged"), other = Temp("mother");
  ASSERT_EQ(Capsim(SweepArgs(full)).exit_code, 0);
  for (const auto& [dir, shard] : {std::pair{s0, "0/3"}, {s1, "1/3"}, {s2, "2/3"}}) {
    auto args = SweepArgs(dir);
    args.insert(args.end(), {"--shard", shard});
    ASSERT_EQ(Capsim(args).exit_code, 0);
  }
  EXPECT_EQ(sim::ReadSweepCsv(s0 + "/sweep.csv").size(), 3u);  // runs 0 and 3
  RunResult m = Capsim({"sweep", "merge", s0, s1, s2, "--out", merged});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_EQ(Comparable(merged), Comparable(full));
  // a missing shard
  const std::string m2 = Temp("m2");
  m = Capsim({"sweep", "merge", s0, s2, "--out", m2});
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_THAT(m.err, HasSubstr("shard 1/3 is missing"));
  EXPECT_FALSE(fs::exists(m2));
  // a shard of another sweep (different duration)
  auto args = SweepArgs(other);
  args[5] = "run.duration=0.05";
  args.insert(args.end(), {"--shard", "1/3"});
  ASSERT_EQ(Capsim(args).exit_code, 0);
  m = Capsim({"sweep", "merge", s0, other, s2, "--out", Temp("m3")});
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_THAT(m.err, HasSubstr("different sweep"));
}

// Through matplotlib (python/tests checks the figure's content): a PNG, and one line, exit 2, no
// file for a key that is not a column.
TEST(SweepCli, PlotWritesAFigure) {
  const std::string a = Temp("plot");
  ASSERT_EQ(Capsim(SweepArgs(a)).exit_code, 0);
  const RunResult r = Capsim({"sweep", "plot", a, "--x", "tether.bending_stiffness", "--logx", "--y",
                              "steps,simulated_time_s", "--out", a + "/plot.png"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ReadAll(a + "/plot.png").substr(1, 3), "PNG");
  for (const char* bad : {"--x", "--y"}) {
    std::vector<std::string> args = {"sweep", "plot", a, "--x", "tether.bending_stiffness", "--out", a + "/p.png"};
    args.insert(args.end(), {bad, "nope"});
    if (std::string(bad) == "--x") args = {"sweep", "plot", a, "--x", "nope", "--out", a + "/p.png"};
    const RunResult e = Capsim(args);
    EXPECT_EQ(e.exit_code, 2) << bad;
    EXPECT_THAT(e.err, HasSubstr("nope"));
    EXPECT_EQ(std::count(e.err.begin(), e.err.end(), '\n'), 1) << e.err;
    EXPECT_FALSE(fs::exists(a + "/p.png"));
  }
}

}  // namespace
}  // namespace capsim
