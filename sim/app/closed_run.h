#pragma once
// `capsim run` for a scene with a trajectory: K trials of the closed loop (seeds seed..seed+K-1),
// DIR/log.csv + DIR/summary.json for one trial, else DIR/trial_<k>/ per trial and DIR/summary.json
// pooling every trial's samples; then the scene's `expect:` bounds on the (pooled) summary.
#include <cstdint>
#include <string>

#include "sim/scene.h"
#include "sim/world.h"

namespace capsim::app {

// Prints a short report on stdout; throws RunFailure (exit 1) if a trial stopped or a bound
// failed, after writing every file and naming each failed bound on stderr.
void RunClosedLoopTrials(const sim::Scene& scene, const sim::ArmModel& arm, const std::string& out,
                         int trials);

}  // namespace capsim::app
