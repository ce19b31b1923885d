// Closed-loop trials (see closed_loop_trials.h).
#include "sim/closed_loop_trials.h"

#include <filesystem>
#include <fstream>

#include "common/input_error.h"

namespace capsim::sim {
namespace {

void WriteJson(const std::filesystem::path& file, const nlohmann::json& j) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  std::ofstream out(tmp);
  out << j.dump(2) << "\n";
  out.close();
  if (!out) throw InputError(tmp.string() + ": cannot write");
  std::filesystem::rename(tmp, file);
}

}  // namespace

TrialsResult RunClosedLoopTrials(const Scene& scene, const ArmModel& arm, const std::string& out, int trials,
                                 const TrialsOptions& options) {
  const std::filesystem::path dir(out);
  std::vector<ClosedLoopSamples> samples;
  nlohmann::json per_trial = nlohmann::json::array();
  TrialsResult result;
  for (int k = 0; k < trials; ++k) {
    Scene trial = scene;
    trial.run.seed = scene.run.seed + static_cast<std::uint64_t>(k);
    const std::string trial_dir = out.empty() ? std::string() : (trials == 1 ? dir : dir / ("trial_" + std::to_string(k))).string();
    if (options.before_trial) options.before_trial(k, trial_dir, trial);
    const ClosedLoopResult r = RunClosedLoop(trial, arm, trial_dir, options.progress ? options.progress(k) : nullptr,
                                             options.on_step);
    samples.push_back(r.samples);
    nlohmann::json t = MetricsJson(r.samples);
    t["seed"] = trial.run.seed;
    t["dir"] = trial_dir;
    t["status"] = r.run.status;
    per_trial.push_back(t);
    if (!r.run.ok) {
      result.stopped.push_back("trial " + std::to_string(k) + " (seed " + std::to_string(trial.run.seed) +
                               ") stopped: " + r.run.status);
    }
  }
  result.pooled = PoolSamples(samples);
  result.summary = MetricsJson(result.pooled);
  if (trials > 1) {
    result.summary["scene"] = scene.file;
    result.summary["trials"] = per_trial;
    result.summary["pooled"] = true;
    result.summary["ok"] = result.stopped.empty();
    if (!out.empty()) WriteJson(dir / "summary.json", result.summary);
  }
  return result;
}

}  // namespace capsim::sim
