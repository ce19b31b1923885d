#pragma once
// K trials of the closed loop (seeds seed..seed+K-1), as `capsim run` and the Python module run
// them: DIR/log.csv + DIR/summary.json for one trial; for several, DIR/trial_<k>/ per trial and
// DIR/summary.json pooling every trial's samples (sim::PoolSamples), with the per-trial figures.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/closed_loop.h"

namespace capsim::sim {

struct TrialsResult {
  nlohmann::json summary;            // the pooled summary (DIR/summary.json for several trials)
  ClosedLoopSamples pooled;
  std::vector<std::string> stopped;  // "trial k (seed s) stopped: <status>", one per stopped trial
};

struct TrialsOptions {
  // Before trial k runs into `dir` with `scene` (its seed set): e.g. its run_source.json.
  std::function<void(int k, const std::string& dir, const Scene& scene)> before_trial;
  // Progress of trial k, as RunClosedLoop's (empty: none).
  std::function<std::function<void(double)>(int k)> progress;
  std::function<void(const World&)> on_step;  // after every step of every trial
};

// out empty: no files. The scene's `expect:` bounds are not evaluated here (CheckExpect).
TrialsResult RunClosedLoopTrials(const Scene& scene, const ArmModel& arm, const std::string& out, int trials,
                                 const TrialsOptions& options = {});

}  // namespace capsim::sim
