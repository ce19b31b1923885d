// Physics step cost: us per World::Step for tethers of 10, 20, 30, 40, 80 links (20 mm each; 30 is
// the line and sine scenes' tether) in the
// geometry of scenes/drag.yaml, with and without the arm, in two placements:
//   floor:   tether and capsule lying on the floor (EPM weakened below the capsule's weight);
//   barrier: tether on the floor, capsule pressed against the barrier plate by the EPM (the drag
//            scene's start);
// and the real-time factor of the drag scene (its first second: settling against the plate, then
// the start of the drag). Medians:
//   sim_step_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Extra scene overrides for experiments (solver settings, dt ...): CAPSIM_BENCH_SET="k=v;k=v".
// The drag scene uses the soft contacts (tether damping 1e-5, as the line and sine scenes);
// Bullet's contact rows: CAPSIM_BENCH_SET="physics.contact=bullet;physics.solver_iterations=10".
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "sim/run_open_loop.h"
#include "bench/bench_scenes.h"
#include "scene/scene_chain.h"
#include "scene/scene_loader.h"
#include "sim/world.h"

namespace {

using capsim::sim::Scene;

std::string DragPath() { return capsim::bench::ScenePath("drag.yaml"); }
using capsim::bench::ExtraOverrides;

Scene StepScene(int links, bool on_floor) {
  // keep the tether's link length at 20 mm: the root moves back with the length.
  const double length = 0.02 * links;
  // tether axis in line with the capsule's: the capsule on the floor (z = radius) or at the plate;
  // the tether falls onto the floor during the settling steps.
  const double z_tether = on_floor ? 0.010 : 0.020;
  // the floor 4 m long (the scene's is 2 m): an 80-link (1.6 m) tether's root end would hang off it
  std::vector<std::string> set = {
      "floor.size=[4.0, 2.0, 0.1]",
      "tether.links=" + std::to_string(links), "tether.length=" + std::to_string(length),
      "tether.anchor.position=[" + std::to_string(0.189 - length) + ", 0.0, " + std::to_string(z_tether) + "]"};
  if (on_floor) {
    // the capsule's rear end stays at the tether end; 0.05 T leaves ~0.1 N of pull (< 0.12 N weight)
    set.push_back("capsule.initial.position=[0.2, 0.0, " + std::to_string(z_tether) + "]");
    set.push_back("epm.remanence=0.05");
  }
  for (const std::string& e : ExtraOverrides()) set.push_back(e);
  return capsim::sim::LoadScene(DragPath(), set);
}

void BM_Step(benchmark::State& state) {
  const int links = static_cast<int>(state.range(0));
  const bool with_arm = state.range(1) != 0;
  const bool on_floor = state.range(2) == 0;
  const Scene scene = StepScene(links, on_floor);
  std::unique_ptr<capsim::sim::ArmModel> arm;
  if (with_arm) {
    arm = std::make_unique<capsim::sim::ArmModel>();
    arm->chain = capsim::sim::LoadSceneChain(scene);
  }
  capsim::sim::World world(scene, arm.get());
  if (!capsim::bench::Settle(state, world, 300)) return;  // settle: the contacts exist
  capsim::bench::TimeSteps(state, world);
  state.SetLabel(on_floor ? "floor" : "barrier");
}
// args: links, arm (0/1), placement (0 floor, 1 barrier)
BENCHMARK(BM_Step)->ArgsProduct({{10, 20, 30, 40, 80}, {0, 1}, {0, 1}})->Unit(benchmark::kMicrosecond)->MinTime(0.2);

void BM_DragRealTimeFactor(benchmark::State& state) {
  std::vector<std::string> set = ExtraOverrides();
  const Scene scene = capsim::sim::LoadScene(DragPath(), set);
  capsim::sim::ArmModel arm;
  arm.chain = capsim::sim::LoadSceneChain(scene);
  const double seconds = 2.0;  // 1 s settling + 1 s of the drag
  const int steps = static_cast<int>(seconds / scene.physics.dt);
  const capsim::sim::ScriptHook script(scene, arm.chain);  // the scene's EPM path, solved by IK
  for (auto _ : state) {
    capsim::sim::World world(scene, &arm);
    for (int i = 0; i < steps; ++i) {
      world.SetJointTargets(script(world.time()));
      const auto r = world.Step();
      if (!r.ok()) {
        state.SkipWithError(r.message.c_str());
        break;
      }
    }
  }
  // one iteration simulates `seconds`: the rate of iterations times that is the real-time factor.
  state.counters["real_time_factor"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * seconds, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DragRealTimeFactor)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
