// The exit codes as documented (docs/outputs.md), one class each: 0 ok; 1 the command ran but a
// run or a bound failed (its outputs are kept); 2 bad input or an output that cannot be written,
// with one line on stderr, nothing on stdout and nothing left on disk. A user's mistake never
// exits 3 (a defect of CapSim).
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/app/cli_runner.h"

namespace capsim::cli_test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// A rejected command: exit 2, one line on stderr that contains `what`, nothing on stdout, and
// `out` (when given) not created.
void ExpectRejected(const std::vector<std::string>& args, const std::string& what,
                    const std::string& out = "") {
  const RunResult r = RunCapsim(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr(what));
  EXPECT_EQ(r.out, "");
  if (!out.empty()) {
    EXPECT_FALSE(fs::exists(out)) << out << " was left behind";
  }
}

TEST(ExitCodes, OkIsZero) {
  const RunResult r = RunCapsim({"check", SourcePath("scenes/sine.yaml")});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
}

TEST(ExitCodes, AMissedBoundIsOneAndKeepsTheRun) {
  const std::string out = TempPath("missed_bound");
  fs::remove_all(out);
  const RunResult r = RunCapsim({"run", SourcePath("scenes/sine.yaml"), "--out", out, "--trials", "1",
                                 "--set", "run.duration=8", "--set",
                                 "expect={lateral_deviation_max_mm: {max: 1e-6}}"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("bound failed: expect.lateral_deviation_max_mm"));
  EXPECT_THAT(r.out, HasSubstr("FAILED"));
  EXPECT_TRUE(fs::exists(out + "/log.csv"));
  EXPECT_TRUE(fs::exists(out + "/summary.json"));
  fs::remove_all(out);
}

TEST(ExitCodes, AnUnknownKeyIsTwo) {
  const std::string out = TempPath("unknown_key");
  ExpectRejected({"run", SourcePath("scenes/drag.yaml"), "--out", out, "--set", "tether.lenght=1"},
                 "did you mean 'tether.length'", out);
}

TEST(ExitCodes, AnOutputThatCannotBeCreatedIsTwo) {
  ExpectRejected({"run", SourcePath("scenes/drag.yaml"), "--out", "/proc/capsim/out"},
                 "--out /proc/capsim/out: cannot create the folder");
  ExpectRejected({"sweep", SourcePath("scenes/drag.yaml"), "--out", "/proc/capsim/sweep", "--set",
                  "run.duration=0.1"},
                 "--out /proc/capsim/sweep: cannot create the folder");
}

TEST(ExitCodes, AnOutputThatIsAFileIsTwo) {
  const std::string file = WriteFile("not_a_folder", "x");
  ExpectRejected({"run", SourcePath("scenes/drag.yaml"), "--out", file}, "expected a folder");
  EXPECT_TRUE(fs::is_regular_file(file));
  fs::remove(file);
}

// A value that only the world's construction rejects (the soft contacts have no rolling
// resistance): `check`, `run` and `sweep` reject it alike, and the run leaves no folder behind.
TEST(ExitCodes, WhatTheWorldRejectsCheckRejectsAndRunLeavesNothing) {
  const std::string bad = "capsule.rolling_friction=1e-4";
  const std::string what = "capsule.rolling_friction";
  ExpectRejected({"check", SourcePath("scenes/sine.yaml"), "--set", bad}, what);
  const std::string out = TempPath("world_rejects") + "/nested/run";
  ExpectRejected({"run", SourcePath("scenes/sine.yaml"), "--out", out, "--set", bad}, what,
                 TempPath("world_rejects"));
  const std::string sweep = TempPath("world_rejects_sweep");
  ExpectRejected({"sweep", SourcePath("scenes/drag.yaml"), "--out", sweep, "--set",
                  "capsule.rolling_friction=0,1e-4"},
                 what, sweep);
}

// A folder that holds a run's results is not overwritten by accident: exit 2 and nothing changed;
// with --force the run's own files are replaced and nothing else in the folder is touched.
TEST(ExitCodes, AnotherRunsResultsAreReplacedOnlyWithForce) {
  const std::string out = TempPath("claimed");
  fs::remove_all(out);
  const std::vector<std::string> run = {"run", SourcePath("scenes/drag.yaml"), "--out", out,
                                        "--set", "run.duration=0.1"};
  ASSERT_EQ(RunCapsim(run).exit_code, 0);
  const std::string first_log = ReadAll(out + "/log.csv");
  std::ofstream(out + "/notes.txt") << "mine";
  ExpectRejected(run, "holds the results of another run");
  EXPECT_EQ(ReadAll(out + "/log.csv"), first_log);
  const std::vector<std::string> longer = {"run", SourcePath("scenes/drag.yaml"), "--out", out,
                                           "--set", "run.duration=0.2", "--force"};
  const RunResult r = RunCapsim(longer);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(ReadAll(out + "/log.csv"), first_log);
  EXPECT_EQ(ReadAll(out + "/notes.txt"), "mine");
  fs::remove_all(out);
}

// Numbers on the command line: NaN, zero or negative where a positive value is meant is one short
// line naming the option (no silent default, no 309-digit range), for capsim and capsim-control.
TEST(ExitCodes, BadNumbersOnTheCommandLineAreTwoInOneShortLine) {
  const std::string run_dir = TempPath("numbers_run");
  fs::remove_all(run_dir);
  ASSERT_EQ(RunCapsim({"run", SourcePath("scenes/drag.yaml"), "--out", run_dir, "--set",
                       "run.duration=0.05"}).exit_code, 0);
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"serve", SourcePath("scenes/sine.yaml"), "--out", TempPath("numbers_serve"), "--timeout", "nan"},
       "--timeout: expected a finite number > 0, got nan"},
      {{"serve", SourcePath("scenes/sine.yaml"), "--out", TempPath("numbers_serve"), "--timeout", "-1"},
       "--timeout: expected a finite number > 0, got -1"},
      {{"run", SourcePath("scenes/sine.yaml"), "--out", TempPath("numbers_trials"), "--trials", "0"},
       "--trials: expected a finite number > 0, got 0"},
      {{"render", run_dir, "--out", TempPath("numbers.mp4"), "--width", "0"}, "got 0x"},
      {{"render", run_dir, "--out", TempPath("numbers.mp4"), "--fps", "0"}, "--fps: expected a frame rate"},
  };
  for (const auto& [args, what] : cases) {
    const RunResult r = RunCapsim(args);
    EXPECT_EQ(r.exit_code, 2) << args[0] << " " << args.back() << ": " << r.err;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    EXPECT_LT(r.err.size(), 200u) << r.err;
    EXPECT_THAT(r.err, HasSubstr(what));
  }
  for (const auto& [option, value] : std::vector<std::pair<std::string, std::string>>{
           {"--max-force", "nan"}, {"--sensor-wait", "nan"}, {"--timeout", "0"}}) {
    test_process::Process p;
    p.Start("capsim-control",
            {SourcePath("scenes/sine.yaml"), "--robot-port", "5000", "--sensor-port", "5001", option, value},
            TempPath("control_out.txt"), TempPath("control_err.txt"));
    p.Wait();
    EXPECT_EQ(p.exit_code, 2) << option << " " << value << ": " << p.err;
    EXPECT_THAT(p.err, HasSubstr(option + ": expected a finite number"));
    EXPECT_LT(p.err.size(), 200u) << p.err;
  }
  fs::remove_all(run_dir);
}

// A write that fails mid-run (here a file-size limit of 40 kB, as a full disk would) stops the run
// at once with exit 2 naming the file, and no file appears under its final name.
TEST(ExitCodes, AFailingWriteStopsTheRunNamingTheFile) {
  const std::string out = TempPath("full");
  fs::remove_all(out);
  const std::string err = TempPath("full_err.txt");
  const std::string command = "ulimit -f 40; trap '' XFSZ; exec " + std::string(CAPSIM_BINARY_DIR) +
                              "/capsim run " + SourcePath("scenes/drag.yaml") + " --out " + out +
                              " > /dev/null 2> " + err;
  const int status = std::system(("bash -c \"" + command + "\"").c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string message = ReadAll(err);
  EXPECT_THAT(message, HasSubstr("log.csv.tmp: cannot write"));
  EXPECT_EQ(Lines(message), 1) << message;
  EXPECT_FALSE(fs::exists(out + "/log.csv"));
  EXPECT_FALSE(fs::exists(out + "/summary.json"));
  fs::remove_all(out);
}

TEST(ExitCodes, AZeroBendingStiffnessIsRejectedAtItsLine) {
  ExpectRejected({"check", SourcePath("scenes/sine.yaml"), "--set", "tether.bending_stiffness=0"},
                 "tether.bending_stiffness: expected a finite number > 0, got 0");
}

}  // namespace
}  // namespace capsim::cli_test
