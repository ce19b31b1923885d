#pragma once
// What the simulator's benchmarks share: the shipped scenes' paths and extra overrides from the
// environment (CAPSIM_BENCH_SET="key=value;key=value", e.g. physics.dt=0.001).
#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "sim/world.h"

namespace capsim::bench {

// scenes/<name> of the source tree (CMake passes absolute source paths, so __FILE__ locates it).
inline std::string ScenePath(const std::string& name) {
  const std::string here = __FILE__;
  return here.substr(0, here.rfind('/')) + "/../scenes/" + name;
}

inline std::vector<std::string> ExtraOverrides() {
  std::vector<std::string> out;
  const char* env = std::getenv("CAPSIM_BENCH_SET");
  if (!env) return out;
  const std::string s = env;
  for (std::size_t start = 0; start <= s.size();) {
    const std::size_t end = std::min(s.find(';', start), s.size());
    if (end > start) out.push_back(s.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

// Steps the world `steps` times untimed (a settled start); false (and the benchmark skipped with
// the step's message) if one fails.
inline bool Settle(benchmark::State& state, sim::World& world, int steps) {
  for (int i = 0; i < steps; ++i) {
    const sim::StepResult r = world.Step();
    if (!r.ok()) {
      state.SkipWithError(r.message.c_str());
      return false;
    }
  }
  return true;
}

// The timed loop: one World::Step per iteration, and the counters every step benchmark reports:
// us_per_step, contacts (contact points per step) and passes (the soft contacts' articulated
// solves per step: 1 + the stick/slide re-solves, tether/soft_contacts.h).
inline void TimeSteps(benchmark::State& state, sim::World& world) {
  long contacts = 0, passes = 0;
  for (auto _ : state) {
    const sim::StepResult r = world.Step();
    if (!r.ok()) {
      state.SkipWithError(r.message.c_str());
      break;
    }
    contacts += world.ContactPoints();
    if (const auto* soft = world.tether().soft_contacts()) passes += soft->passes();
  }
  const double n = static_cast<double>(std::max<benchmark::IterationCount>(state.iterations(), 1));
  state.counters["us_per_step"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 1e-6, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["contacts"] = static_cast<double>(contacts) / n;
  state.counters["passes"] = static_cast<double>(passes) / n;
}

}  // namespace capsim::bench
