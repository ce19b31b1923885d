// capsim serve + capsim-control end to end (the two programs over loopback UDP) against the
// in-process `capsim run` on a short piece of scenes/sine.yaml: lock-step gives the same log.csv
// byte for byte (every joint target, pose and force of every tick), in truth-noise and in
// sensors mode (estimates included); real-time mode the same metrics within noise; bad input
// exits 2 with nothing on stdout.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process.h"

namespace capsim::hardware_test {
namespace {

std::string Scene() { return std::string(CAPSIM_SOURCE_DIR) + "/scenes/sine.yaml"; }

// Short and cheap, but through the start of the path: 1.2 s simulated, the path from 0.2 s,
// metrics from 0.4 s, a 10-link tether (the same overrides for every run compared).
std::vector<std::string> Sets() {
  return {"--set", "run.duration=1.2", "--set", "trajectory.start_time=0.2",
          "--set", "trajectory.transient=0.2", "--set", "tether.links=10"};
}

std::vector<std::string> With(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

struct Served {
  Process serve, control;
};

// Starts capsim-control first (it repeats its hello until the arm answers), then capsim serve.
// extra: --set overrides for both programs (after Sets()).
void Serve(const std::string& out, const std::vector<std::string>& serve_flags, Served* s,
           const std::vector<std::string>& extra = {}) {
  const int robot = FreeUdpPort();
  int sensor = FreeUdpPort();
  while (sensor == robot) sensor = FreeUdpPort();
  s->control.Start("capsim-control",
                   With(With(With({Scene()}, Sets()), extra),
                        {"--robot-port", std::to_string(robot), "--sensor-port",
                         std::to_string(sensor), "--timeout", "20", "--events", out + ".events.csv"}),
                   std::filesystem::path(out).filename().string() + "_control");
  s->serve.Start("capsim", With(With(With({"serve", Scene()}, Sets()), extra),
                                With({"--robot-port", std::to_string(robot), "--sensor-port",
                                      std::to_string(sensor), "--out", out, "--timeout", "10"},
                                     serve_flags)),
                 std::filesystem::path(out).filename().string() + "_serve");
  s->serve.Wait();
  s->control.Wait();
}

std::vector<std::string> Split(const std::string& text, char sep) {
  std::vector<std::string> parts;
  std::string::size_type begin = 0;
  for (;;) {
    const std::string::size_type end = text.find(sep, begin);
    parts.push_back(text.substr(begin, end == std::string::npos ? std::string::npos : end - begin));
    if (end == std::string::npos) return parts;
    begin = end + 1;
  }
}
std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines = Split(text, '\n');
  if (!lines.empty() && lines.back().empty()) lines.pop_back();
  return lines;
}
std::vector<std::string> Fields(const std::string& line) { return Split(line, ','); }

nlohmann::json Summary(const std::string& dir) {
  return nlohmann::json::parse(ReadAll(dir + "/summary.json"));
}

TEST(ServeCli, LockStepEqualsTheInProcessRunBitForBit) {
  const std::string in_process = TempPath("run"), served = TempPath("serve");
  Process run;
  run.Start("capsim", With(With({"run", Scene()}, Sets()), {"--trials", "1", "--out", in_process}),
            "run");
  run.Wait();
  Served s;
  Serve(served, {"--lock-step"}, &s);
  ASSERT_EQ(s.serve.exit_code, run.exit_code) << s.serve.err;
  EXPECT_EQ(s.control.exit_code, 0) << s.control.err << s.control.out;
  const std::string a = ReadAll(in_process + "/log.csv"), b = ReadAll(served + "/log.csv");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), std::count(b.begin(), b.end(), '\n'));
  EXPECT_TRUE(a == b) << "log.csv differs between capsim run and capsim serve + capsim-control";
  const nlohmann::json ja = Summary(in_process), jb = Summary(served);
  for (const char* key : {"lateral_deviation_mean_mm", "lateral_deviation_max_mm",
                          "heading_error_mean_rad", "max_magnetic_force_N", "metric_samples"}) {
    ASSERT_TRUE(ja.contains(key)) << key;
    EXPECT_EQ(ja[key], jb[key]) << key;  // exactly: the same numbers
  }
  const nlohmann::json hw = nlohmann::json::parse(ReadAll(served + "/hardware.json"));
  EXPECT_EQ(hw["watchdog_ticks"], 0);
  EXPECT_EQ(hw["ticks"], hw["answered"]);
  EXPECT_NE(s.control.out.find("session: bye"), std::string::npos) << s.control.out;
}

// localization.mode sensors: capsim serve sends the simulated Hall triplets and IMU as
// sensor-frame packets, capsim-control runs the estimator, and the estimate it stepped on comes
// back in the joint-targets packet (protocol v2), so the est_* and estimator_status columns are
// the controller's, as in process. Two variants: the committed scene's estimator (every tick
// estimated on this stretch) and one with a 0.2% residual gate, which rejects a quarter to two
// thirds of the samples (no-convergence: the node holds with the estimator's message), so the
// rejection path is compared byte for byte too.
TEST(ServeCli, LockStepEqualsTheInProcessRunBitForBitInSensorsMode) {
  const std::vector<std::string> sensors = {"--set", "localization.mode=sensors"};
  const std::vector<std::string> strict = {
      "--set", "localization.mode=sensors", "--set",
      "localization.sensors.estimator.max_relative_residual=0.002"};
  int variant = 0;
  for (const std::vector<std::string>& extra : {sensors, strict}) {
    SCOPED_TRACE(variant == 0 ? "sensors" : "sensors, strict residual gate");
    const std::string in_process = TempPath("run_sensors" + std::to_string(variant)),
                      served = TempPath("serve_sensors" + std::to_string(variant));
    Process run;
    run.Start("capsim",
              With(With(With({"run", Scene()}, Sets()), extra), {"--trials", "1", "--out", in_process}),
              "run_sensors" + std::to_string(variant));
    run.Wait();
    Served s;
    Serve(served, {"--lock-step"}, &s, extra);
    ASSERT_EQ(s.serve.exit_code, run.exit_code) << s.serve.err;
    EXPECT_EQ(s.control.exit_code, 0) << s.control.err << s.control.out;
    const std::string a = ReadAll(in_process + "/log.csv"), b = ReadAll(served + "/log.csv");
    ASSERT_GT(a.size(), 1000u);
    EXPECT_TRUE(a == b) << "log.csv differs between capsim run and capsim serve + capsim-control";
    // the comparison covers estimates: the rows carry estimator codes, ok ones with a finite
    // pose (a run whose est_* columns were all NaN would compare equal for the wrong reason)
    const std::vector<std::string> rows = Lines(a);
    const std::vector<std::string> header = Fields(rows.at(0));
    const auto col = [&](const std::string& name) {
      const auto it = std::find(header.begin(), header.end(), name);
      EXPECT_NE(it, header.end()) << name;
      return static_cast<std::size_t>(it - header.begin());
    };
    const std::size_t status_col = col("estimator_status [code]"), x_col = col("est_x [m]");
    int ok = 0, rejected = 0;
    for (std::size_t i = 2; i < rows.size(); ++i) {  // row 1 is t = 0, before any tick
      const std::vector<std::string> f = Fields(rows[i]);
      ASSERT_GT(f.size(), std::max(status_col, x_col)) << i;
      if (f[status_col] == "0") {
        ++ok;
        EXPECT_NE(f[x_col], "nan") << i;
      } else {
        ++rejected;
        EXPECT_EQ(f[x_col], "nan") << i;
      }
    }
    // how many the strict gate rejects depends on the capsule's motion (any change to the physics
    // moves it, anywhere from 29 to 75 of 120); what matters is that both paths were compared
    const int ticks = static_cast<int>(rows.size()) - 2;
    if (variant == 0) {
      EXPECT_GT(ok, ticks * 9 / 10);
    }
    if (variant == 1) {
      EXPECT_GE(std::min(ok, rejected), 10);
    }
    const nlohmann::json ja = Summary(in_process), jb = Summary(served);
    for (const char* key : {"lateral_deviation_mean_mm", "heading_error_mean_rad",
                            "estimate_position_error_mean_mm", "estimate_heading_error_max_rad",
                            "estimate_rejected_ticks", "max_magnetic_force_N", "metric_samples"}) {
      ASSERT_TRUE(ja.contains(key)) << key;
      EXPECT_EQ(ja[key], jb[key]) << key;  // exactly: the same numbers
    }
    EXPECT_EQ(jb["localization_mode"], "sensors");
    const nlohmann::json hw = nlohmann::json::parse(ReadAll(served + "/hardware.json"));
    EXPECT_EQ(hw["watchdog_ticks"], 0);
    EXPECT_EQ(hw["ticks"], hw["answered"]);
    ++variant;
  }
}

TEST(ServeCli, RealTimeGivesTheSameMetricsWithinNoise) {
  const std::string lock = TempPath("lock"), rt = TempPath("rt");
  Served a, b;
  Serve(lock, {"--lock-step"}, &a);
  Serve(rt, {"--real-time"}, &b);
  // exit 1 on this short run is the scene's expect: bounds (set for the full 65 s), as capsim run
  ASSERT_TRUE(a.serve.exit_code == 0 || a.serve.exit_code == 1) << a.serve.err;
  ASSERT_EQ(b.serve.exit_code, a.serve.exit_code) << b.serve.err;
  const nlohmann::json ja = Summary(lock), jb = Summary(rt);
  // Same seed, so the same localization noise; real time differs by one control period of
  // latency (the newest targets are the previous tick's) and scheduling jitter. Over 0.8 s of
  // path at 1 cm/s that moves the capsule by far less than the 6 mm noise: the mean lateral
  // deviation may differ by 1 mm (or 25%), the force by 10%.
  const double la = ja["lateral_deviation_mean_mm"], lb = jb["lateral_deviation_mean_mm"];
  EXPECT_NEAR(lb, la, std::max(1.0, 0.25 * la));
  const double fa = ja["max_magnetic_force_N"], fb = jb["max_magnetic_force_N"];
  EXPECT_NEAR(fb, fa, 0.1 * fa);
  EXPECT_EQ(ja["metric_samples"], jb["metric_samples"]);
  const nlohmann::json hw = nlohmann::json::parse(ReadAll(rt + "/hardware.json"));
  EXPECT_EQ(hw["mode"], "real-time");
  EXPECT_EQ(hw["watchdog_ticks"], 0);
  // paced: never faster than real time
  EXPECT_LE(jb["real_time_factor"].get<double>(), 1.05);
}

TEST(ServeCli, BadInputExitsTwoWithNothingOnStdout) {
  const std::string out = TempPath("bad");
  Process p;
  p.Start("capsim", {"serve", Scene(), "--robot-port", "40000", "--sensor-port", "40000", "--out", out},
          "bad1");
  p.Wait();
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_EQ(p.out, "");
  EXPECT_NE(p.err.find("--sensor-port"), std::string::npos) << p.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  Process c;
  c.Start("capsim-control", {"/no/such/scene.yaml", "--robot-port", "1", "--sensor-port", "2"}, "bad2");
  c.Wait();
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_EQ(c.out, "");
  EXPECT_NE(c.err.find("scene.yaml"), std::string::npos) << c.err;
  Process d;
  d.Start("capsim-control", {Scene(), "--robot-port", "0", "--sensor-port", "2"}, "bad3");
  d.Wait();
  EXPECT_EQ(d.exit_code, 2);
  EXPECT_NE(d.err.find("--robot-port"), std::string::npos) << d.err;
}

TEST(ServeCli, NoControllerFailsTheRunWithItsReason) {
  const std::string out = TempPath("alone");
  Process p;
  p.Start("capsim", With(With({"serve", Scene()}, Sets()),
                         {"--robot-port", std::to_string(FreeUdpPort()), "--sensor-port",
                          std::to_string(FreeUdpPort()), "--connect-timeout", "0.3", "--out", out}),
          "alone");
  p.Wait();
  EXPECT_EQ(p.exit_code, 1);
  EXPECT_NE(p.err.find("no capsim-control said hello"), std::string::npos) << p.err;
  EXPECT_NE(ReadAll(out + "/events.csv").find("stop"), std::string::npos);
  // it says only what it wrote: no run, no summary, no "results:" line naming one
  EXPECT_FALSE(std::filesystem::exists(out + "/summary.json"));
  EXPECT_EQ(p.out.find("results:"), std::string::npos) << p.out;
}

}  // namespace
}  // namespace capsim::hardware_test
