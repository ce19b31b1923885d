// The closed loop in the simulator: a short run of the paper's sine with bounds, determinism,
// the noise stream, load-time rejection of bad control/trajectory input, and the stop on lost
// coupling with the log kept.
#include "sim/closed_loop.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "scene/scene_chain.h"
#include "scene/scene_loader.h"

namespace capsim::sim {
namespace {

using ::testing::HasSubstr;

const std::string kSine = std::string(CAPSIM_SOURCE_DIR) + "/scenes/sine.yaml";
const std::string kLine = std::string(CAPSIM_SOURCE_DIR) + "/scenes/line.yaml";

std::string LoadError(const std::string& file, const std::vector<std::string>& overrides) {
  try {
    LoadScene(file, overrides);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

std::filesystem::path TempDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("capsim_closed_loop_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(GaussianNoise, SameSeedSameStreamAndStandardMoments) {
  GaussianNoise a(7), b(7), c(8);
  int differ = 0;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.Next();
    EXPECT_EQ(x, b.Next());  // bit-identical: the generator and transform are fixed
    differ += x != c.Next();
  }
  EXPECT_GT(differ, 990);
  // mean and variance of N samples: standard errors 1/sqrt(N) and sqrt(2/N); 5 of them is a
  // false-failure chance below 1e-6 for a correct generator.
  const int n = 200000;
  GaussianNoise g(1);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = g.Next();
    sum += x, sum2 += x * x;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0, 5 / std::sqrt(n));
  EXPECT_NEAR(var, 1, 5 * std::sqrt(2.0 / n));
}

TEST(ClosedLoopScene, PaperScenesLoadWithTheirSections) {
  const Scene sine = LoadScene(kSine);
  EXPECT_EQ(sine.trajectory.type, TrajectorySpec::Type::kSine);
  EXPECT_DOUBLE_EQ(sine.localization.noise, 0.006);
  EXPECT_DOUBLE_EQ(sine.control.params.rate, 100);
  EXPECT_EQ(sine.expect.size(), 4u);
  const Scene line = LoadScene(kLine);
  EXPECT_EQ(line.trajectory.type, TrajectorySpec::Type::kLine);
  EXPECT_EQ(line.expect.size(), 2u);
}

TEST(ClosedLoopScene, BadInputRejectedAtLoadNamingTheKey) {
  EXPECT_THAT(LoadError(kSine, {"control.k_p=0"}), HasSubstr("control.k_p: expected a finite number > 0"));
  EXPECT_THAT(LoadError(kSine, {"control.k_o=-0.05"}), HasSubstr("control.k_o: expected"));
  EXPECT_THAT(LoadError(kSine, {"control.damping.lambda=-1"}), HasSubstr("control.damping.lambda"));
  EXPECT_THAT(LoadError(kSine, {"control.model=exact"}), HasSubstr("control.model"));
  EXPECT_THAT(LoadError(kSine, {"localization.mode=gps"}),
              HasSubstr("localization.mode: expected truth-noise or sensors, got 'gps'"));
  EXPECT_THAT(LoadError(kSine, {"localization.sensors.method=kalman"}),
              HasSubstr("localization.sensors.method: expected dipole-inversion or field-map"));
  EXPECT_THAT(LoadError(kSine, {"localization.sensors.hall.noise=-1"}),
              HasSubstr("localization.sensors.hall.noise"));
  EXPECT_THAT(LoadError(kSine, {"localization.sensors.hall.triplets=[{position: [0, 0, 0]}]"}),
              HasSubstr("localization.sensors.hall.triplets: expected a list of exactly two"));
  EXPECT_THAT(LoadError(kSine, {"localization.sensors.imu.rat=100"}),
              HasSubstr("localization.sensors.imu"));
  EXPECT_THAT(LoadError(kSine, {"expect.lateral_mean={max: 1}"}), HasSubstr("expect"));
  EXPECT_THAT(LoadError(kSine, {"trajectory.speed=0"}), HasSubstr("trajectory.speed"));
  // a sine wider than the 0.4 m plate leaves the barrier
  EXPECT_THAT(LoadError(kSine, {"trajectory.amplitude=0.25"}),
              HasSubstr("trajectory: the path leaves the barrier"));
  // on a plate made large enough, a 1.5 m line runs out of the arm's reach
  EXPECT_THAT(LoadError(kLine, {"barriers[0].size=[4, 4, 0.005]", "trajectory.length=1.5"}),
              HasSubstr("trajectory: unreachable path"));
  // messages carry the file and line
  EXPECT_THAT(LoadError(kLine, {"trajectory.length=-1"}), HasSubstr("line.yaml"));
}

struct ShortRun {
  ClosedLoopResult result;
  std::filesystem::path dir;
};

ShortRun RunShortSine(const std::vector<std::string>& overrides, const std::string& name) {
  std::vector<std::string> all = {"run.duration=4", "trajectory.transient=0.5"};
  all.insert(all.end(), overrides.begin(), overrides.end());
  const Scene scene = LoadScene(kSine, all);
  ArmModel arm;
  arm.chain = LoadSceneChain(scene);
  ShortRun run;
  run.dir = TempDir(name);
  run.result = RunClosedLoop(scene, arm, run.dir.string());
  return run;
}

TEST(ClosedLoopRun, ShortSineTracksWithinBoundsAndIsDeterministic) {
  const ShortRun a = RunShortSine({}, "a");
  const ShortRun b = RunShortSine({}, "b");
  ASSERT_TRUE(a.result.run.ok) << a.result.run.status;
  const nlohmann::json ja = MetricsJson(a.result.samples), jb = MetricsJson(b.result.samples);
  // same seed: identical numbers and state (the timing keys excluded)
  for (const char* k : {"lateral_deviation_mean_mm", "lateral_deviation_max_mm",
                        "heading_error_mean_rad", "heading_error_max_rad", "max_magnetic_force_N",
                        "max_barrier_contact_force_N"}) {
    EXPECT_EQ(ja[k].get<double>(), jb[k].get<double>()) << k;
  }
  EXPECT_EQ(a.result.run.state_hash, b.result.run.state_hash);
  // another seed: another noise stream, another state
  const ShortRun c = RunShortSine({"run.seed=2"}, "c");
  EXPECT_NE(a.result.run.state_hash, c.result.run.state_hash);
  // 2.5 s of the sine's first rise after a 0.5 s transient, while the capsule still turns from +x
  // onto the path's 60 degree tangent. Measured with the committed scene (flat shell, k_p 80,
  // holds): lateral 3.27 +- 1.48 mm, max 5.73 mm; heading 0.380 +- 0.131 rad, max 0.648 rad
  // (the flat shell's line contact resists yaw, so the turn takes ~3 s). Bounds: ~1.5-2x those. A
  // sign error or a wrong Jacobian drives the capsule away from the path (deviation growing past
  // the 55 mm amplitude); a dead position loop leaves it on the x axis (mean ~20 mm here); a dead
  // heading loop keeps the error near the initial 1.05 rad.
  EXPECT_EQ(a.result.samples.lateral_m.size(), 250u);  // ticks t = 1.50 .. 3.99 s at 100 Hz
  EXPECT_LT(ja["lateral_deviation_mean_mm"].get<double>(), 6.0);
  EXPECT_LT(ja["lateral_deviation_max_mm"].get<double>(), 12.0);
  EXPECT_LT(ja["heading_error_mean_rad"].get<double>(), 0.6);
  EXPECT_LT(ja["heading_error_max_rad"].get<double>(), 0.95);
  // the EPM holds the capsule against the plate: a force well above its weight, within the limit
  EXPECT_GT(ja["max_magnetic_force_N"].get<double>(), 0.2);
  EXPECT_LT(ja["max_magnetic_force_N"].get<double>(), 6.5);
  // the log has the closed-loop columns and one row per 10 ms
  std::ifstream log(a.dir / "log.csv");
  std::string header;
  std::getline(log, header);
  EXPECT_THAT(header, HasSubstr("est_x [m]"));
  EXPECT_THAT(header, HasSubstr("lateral_deviation [m]"));
  EXPECT_THAT(header, HasSubstr("control_status [code]"));
  int rows = 0;
  for (std::string line; std::getline(log, line);) ++rows;
  EXPECT_EQ(rows, 401);
  std::ifstream js(a.dir / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(js);
  EXPECT_EQ(summary["lateral_deviation_mean_mm"].get<double>(),
            ja["lateral_deviation_mean_mm"].get<double>());
  for (const ShortRun* r : {&a, &b, &c}) std::filesystem::remove_all(r->dir);
}

// The same short sine closed on the simulated sensors and the estimator. Same bounds as the
// truth-noise run (the estimate is better than 6 mm noise, so the tracking is no worse); the
// estimate itself, deterministic, and the truth-noise run's state untouched by the sensor streams.
TEST(ClosedLoopRun, ShortSineOnTheSensorPipelineTracksAndIsDeterministic) {
  const ShortRun a = RunShortSine({"localization.mode=sensors"}, "sa");
  const ShortRun b = RunShortSine({"localization.mode=sensors"}, "sb");
  ASSERT_TRUE(a.result.run.ok) << a.result.run.status;
  EXPECT_EQ(a.result.run.state_hash, b.result.run.state_hash);
  const nlohmann::json j = MetricsJson(a.result.samples);
  // Measured (capsim run scenes/sine.yaml --set run.duration=4 --set trajectory.transient=0.5
  // --set localization.mode=sensors): no rejected tick, estimate error 0.60 mm mean (max 1.76),
  // heading 0.005 rad, while the capsule turns onto the path in stick-slip jumps. Before the IMU's
  // gyro read the mean rate over its period, the instantaneous pitch-rate spikes of the jumps
  // skewed the filter: 56 of 250 ticks rejected, ~3 mm and 0.05 rad. Bounds: a few rejected ticks,
  // 2.5x and 4x the measured errors; every metric tick either estimated or rejected.
  EXPECT_LT(a.result.samples.estimate_rejected_ticks, 10);
  EXPECT_EQ(a.result.samples.estimate_position_m.size() +
                static_cast<std::size_t>(a.result.samples.estimate_rejected_ticks),
            250u);
  EXPECT_LT(j["estimate_position_error_mean_mm"].get<double>(), 1.5);
  EXPECT_LT(j["estimate_heading_error_mean_rad"].get<double>(), 0.02);
  EXPECT_LT(j["lateral_deviation_mean_mm"].get<double>(), 16.0);
  EXPECT_LT(j["lateral_deviation_max_mm"].get<double>(), 27.0);
  // the capsule starts along +x and is turned onto the path in this window: measured 0.33 rad on
  // the sensor pipeline (tree of 23:35, torque hold on); ~50 % margin. A wrong estimator heading
  // would fail the estimate bound above first.
  EXPECT_LT(j["heading_error_mean_rad"].get<double>(), 0.5);
  std::ifstream log(a.dir / "log.csv");
  std::string header;
  std::getline(log, header);
  EXPECT_THAT(header, HasSubstr("estimator_status [code]"));
  EXPECT_THAT(header, HasSubstr("est_position_error [m]"));
  std::filesystem::remove_all(a.dir);
  std::filesystem::remove_all(b.dir);
}

TEST(ClosedLoopRun, LostCouplingStopsTheRunNamingTheCauseAndKeepsTheLog) {
  // the coupling threshold above any force the EPM can exert: the controller reports
  // weak-coupling from the first tick and holds; after failure_time the run stops
  const ShortRun r = RunShortSine({"control.min_coupling_force=100", "control.max_force=200", "control.failure_time=0.2"},
                                  "lost");
  EXPECT_FALSE(r.result.run.ok);
  EXPECT_THAT(r.result.run.status, HasSubstr("control: weak-coupling"));
  EXPECT_NEAR(r.result.run.simulated_time, 0.2, 0.011);
  std::ifstream log(r.dir / "log.csv");
  int rows = 0;
  for (std::string line; std::getline(log, line);) ++rows;
  EXPECT_GE(rows, 20);
  std::ifstream js(r.dir / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(js);
  EXPECT_FALSE(summary["ok"].get<bool>());
  EXPECT_THAT(summary["status"].get<std::string>(), HasSubstr("weak-coupling"));
  std::filesystem::remove_all(r.dir);
}

TEST(ClosedLoopExpect, NamesEachFailedBound) {
  Scene scene = LoadScene(kSine);
  nlohmann::json summary = {{"lateral_deviation_mean_mm", 6.0}, {"lateral_deviation_max_mm", 10.0},
                            {"heading_error_mean_rad", 0.05}};
  const std::vector<std::string> failed = CheckExpect(scene, summary);
  ASSERT_EQ(failed.size(), 2u);  // mean above 5.0; heading max missing
  EXPECT_THAT(failed[0], HasSubstr("expect.lateral_deviation_mean_mm: 6 > max 5"));
  EXPECT_THAT(failed[1], HasSubstr("expect.heading_error_max_rad: not in the summary"));
}

}  // namespace
}  // namespace capsim::sim
