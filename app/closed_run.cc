// Closed-loop trials for `capsim run` (see closed_run.h).
#include "app/closed_run.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/command_registry.h"
#include "app/video_recorder.h"
#include "sim/closed_loop.h"
#include "sim/closed_loop_trials.h"

namespace capsim::app {
namespace {

// "\r[trial 2/4] [#########           ]  45%" on a terminal; nothing otherwise.
class Progress {
 public:
  Progress(int trials) : trials_(trials), tty_(isatty(fileno(stderr)) != 0) {}
  std::function<void(double)> For(int trial) {
    if (!tty_) return {};
    return [this, trial](double f) {
      const int width = 30, filled = static_cast<int>(f * width + 0.5);
      std::fprintf(stderr, "\r[trial %d/%d] [%s%s] %3d%%", trial + 1, trials_,
                   std::string(filled, '#').c_str(), std::string(width - filled, ' ').c_str(),
                   static_cast<int>(100 * f + 0.5));
      std::fflush(stderr);
    };
  }
  void Done() {
    if (tty_) std::fprintf(stderr, "\n");
  }

 private:
  int trials_;
  bool tty_;
};

// A figure for the bounds' lines: four significant digits.
std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

}  // namespace

void RunClosedLoopTrials(const sim::Scene& scene, const sim::ArmModel& arm, const std::string& out,
                         int trials, const TrialOptions& options) {
  const std::filesystem::path dir(out);
  Progress progress(trials);
  sim::TrialsOptions o;
  o.on_step = options.on_step;
  o.progress = [&](int k) { return progress.For(k); };
  o.before_trial = [&](int, const std::string& trial_dir, const sim::Scene& trial) {
    if (trials > 1 && !out.empty() && !options.scene_path.empty())
      WriteRunSource(trial_dir, options.scene_path, options.sets, static_cast<long long>(trial.run.seed));
  };
  sim::TrialsResult result = sim::RunClosedLoopTrials(scene, arm, out, trials, o);
  progress.Done();
  const sim::ClosedLoopSamples& pooled = result.pooled;
  nlohmann::json& summary = result.summary;
  const std::vector<std::string>& stopped = result.stopped;
  const std::vector<std::string> failed = sim::CheckExpect(scene, summary);
  if (failed.empty() && !scene.expect.empty()) summary["expect"] = "passed";
  auto get = [&](const char* key) {
    return summary.contains(key) ? summary[key].get<double>() : std::nan("");
  };
  // no samples (a run shorter than the start-up transient): say so rather than print NaN
  if (pooled.lateral_m.empty()) {
    std::printf("%d trial(s), 0 samples after the start-up transient: no deviation figures\n", trials);
  } else {
    std::printf("%d trial(s), %zu samples: lateral deviation %.3f +- %.3f mm, max %.3f mm; "
                "heading error %.4f +- %.4f rad, max %.4f rad\n",
                trials, pooled.lateral_m.size(), get("lateral_deviation_mean_mm"),
                get("lateral_deviation_std_mm"), get("lateral_deviation_max_mm"),
                get("heading_error_mean_rad"), get("heading_error_std_rad"),
                get("heading_error_max_rad"));
  }
  std::printf("max magnetic force %.4g N, max barrier contact force %.4g N; simulated %.2f s in "
              "%.2f s wall (%.2fx real time)\n",
              pooled.max_magnetic_force, pooled.max_barrier_force, pooled.simulated_time,
              pooled.wall_time, get("real_time_factor"));
  if (get("arm_contact_steps") > 0) {
    std::printf("arm contacts (arm.on_contact: report): %.0f steps, deepest %.3g mm; details in each "
                "trial's summary.json (arm_contact_first)\n",
                get("arm_contact_steps"), get("arm_contact_max_depth_mm"));
  }
  // each of the scene's bounds, held or not (the failed ones are also named on stderr)
  for (const sim::ExpectBound& b : scene.expect) {
    std::string range;
    if (b.has_min) range += ">= " + Num(b.min);
    if (b.has_max) range += (range.empty() ? "" : " and ") + ("<= " + Num(b.max));
    const bool present = summary.contains(b.key) && summary[b.key].is_number();
    const double v = present ? summary[b.key].get<double>() : std::nan("");
    const bool held = present && (!b.has_min || v >= b.min) && (!b.has_max || v <= b.max);
    std::printf("expect %-28s %10s  (%s): %s\n", b.key.c_str(), present ? Num(v).c_str() : "missing",
                range.c_str(), held ? "held" : "FAILED");
  }
  std::printf("results: %s\n", (dir / "summary.json").string().c_str());
  std::fflush(stdout);
  for (const std::string& f : failed) std::cerr << "capsim: bound failed: " << f << "\n";
  if (!stopped.empty()) {
    for (std::size_t i = 1; i < stopped.size(); ++i) std::cerr << "capsim: " << stopped[i] << "\n";
    throw RunFailure(stopped.front());
  }
  if (!failed.empty()) {
    throw RunFailure(std::to_string(failed.size()) + " expect bound(s) failed");
  }
}

}  // namespace capsim::app
