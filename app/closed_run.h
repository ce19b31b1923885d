#pragma once
// `capsim run` for a scene with a trajectory: K trials of the closed loop (seeds seed..seed+K-1),
// DIR/log.csv + DIR/summary.json for one trial, else DIR/trial_<k>/ per trial and DIR/summary.json
// pooling every trial's samples; then the scene's `expect:` bounds on the (pooled) summary.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "scene/scene.h"
#include "sim/world.h"

namespace capsim::app {

struct TrialOptions {
  // With several trials, each DIR/trial_<k>/ gets its own run_source.json (this scene and
  // overrides, the trial's seed), so `capsim render DIR/trial_<k>` replays that trial.
  std::string scene_path;
  std::vector<std::string> sets;
  // After every physics step of every trial (--video: a single trial only).
  std::function<void(const sim::World&)> on_step;
};

// Prints a short report on stdout; throws RunFailure (exit 1) if a trial stopped or a bound
// failed, after writing every file and naming each failed bound on stderr.
void RunClosedLoopTrials(const sim::Scene& scene, const sim::ArmModel& arm, const std::string& out,
                         int trials, const TrialOptions& options = {});

}  // namespace capsim::app
