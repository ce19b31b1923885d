// Physics step cost: us per World::Step for tethers of 10, 20, 40, 80 links lying on the floor
// under the barrier plate of scenes/drag.yaml (capsule pressed against the plate), with and
// without the arm; and the real-time factor of 1 s of the drag scene. Report medians:
//   sim_step_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <memory>
#include <string>

#include <benchmark/benchmark.h>

#include "sim/scene_chain.h"
#include "sim/scene_loader.h"
#include "sim/world.h"

namespace {

using capsim::sim::Scene;

// The scene next to this source file (CMake passes absolute source paths).
std::string DragPath() {
  const std::string here = __FILE__;
  return here.substr(0, here.rfind('/')) + "/../scenes/drag.yaml";
}

Scene DragScene(int links) {
  // keep the tether's link length at 20 mm: the root moves back with the length.
  const double length = 0.02 * links;
  return capsim::sim::LoadScene(DragPath(), {"tether.links=" + std::to_string(links),
                                       "tether.length=" + std::to_string(length),
                                       "tether.anchor.position=[" + std::to_string(0.189 - length) + ", 0.0, 0.020]"});
}

void BM_Step(benchmark::State& state) {
  const int links = static_cast<int>(state.range(0));
  const bool with_arm = state.range(1) != 0;
  const Scene scene = DragScene(links);
  std::unique_ptr<capsim::sim::ArmModel> arm;
  if (with_arm) {
    arm = std::make_unique<capsim::sim::ArmModel>();
    arm->chain = capsim::sim::LoadSceneChain(scene);
  }
  capsim::sim::World world(scene, arm.get());
  for (int i = 0; i < 200; ++i) world.Step();  // settle onto floor and plate: contacts exist
  for (auto _ : state) {
    const auto r = world.Step();
    if (!r.ok()) state.SkipWithError(r.message.c_str());
  }
  state.counters["us_per_step"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 1e-6, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Step)->ArgsProduct({{10, 20, 40, 80}, {0, 1}})->Unit(benchmark::kMicrosecond)->MinTime(0.2);

void BM_DragRealTimeFactor(benchmark::State& state) {
  const Scene scene = capsim::sim::LoadScene(DragPath());
  capsim::sim::ArmModel arm;
  arm.chain = capsim::sim::LoadSceneChain(scene);
  const int steps = static_cast<int>(1.0 / scene.physics.dt);
  for (auto _ : state) {
    capsim::sim::World world(scene, &arm);
    for (int i = 0; i < steps; ++i) world.Step();
  }
  // one iteration simulates 1 s: the rate of iterations is the real-time factor.
  state.counters["real_time_factor"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DragRealTimeFactor)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
