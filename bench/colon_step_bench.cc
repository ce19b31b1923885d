// Physics step cost in the colon phantom (scenes/colon.yaml): us per World::Step for tethers of
// 25 (the scene's), 40 and 80 links, and the real-time factor that implies at the scene's dt. The
// arm is held at q0 (the scene's start, before its closed loop moves it): the EPM presses the
// capsule against the lumen's upper wall (a triangle mesh). The tether lies on the floor outside
// the lumen and rises through its entrance to the capsule; held there, its bending stiffness keeps
// it clear of the lumen's wall inside (links_on_lumen 0 for all three lengths), but each step its
// links within the lumen's bounds still query the mesh (its BVH, tether/sphere_query.h). Medians:
//   colon_step_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Extra scene overrides for experiments (solver settings, dt ...): CAPSIM_BENCH_SET="k=v;k=v".
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/bench_scenes.h"
#include "scene/scene_chain.h"
#include "scene/scene_loader.h"
#include "sim/world.h"

namespace {

using capsim::sim::Scene;

std::string ColonPath() { return capsim::bench::ScenePath("colon.yaml"); }
using capsim::bench::ExtraOverrides;

// Round-trips a double: the loader checks that the root is within tether.length of the capsule's
// rear end, which six decimals could miss by rounding.
std::string Num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

Scene ColonScene(int links) {
  // keep the tether's link length at 20 mm (the scene's 0.5 m over 25 links): the root moves back
  // along the floor with the length, at the scene's root height, the tether straight up to the
  // capsule's rear end; at 25 links this is the scene's own anchor.
  const double length = 0.02 * links;
  const double x_rear = 0.189, z_rear = 0.020;  // capsule at (0.2, 0, 0.02), 22 mm long, Cz = +x
  const double z_root = -0.017;                 // the tether's radius above the floor's top face
  const double dz = z_rear - z_root;
  const double dx = std::sqrt(length * length - dz * dz);
  std::vector<std::string> set = {
      // the floor 4 m long (the scene's is 2 m): an 80-link (1.6 m) tether's root would hang off it
      "floor.size=[4.0, 2.0, 0.1]",
      "tether.links=" + std::to_string(links), "tether.length=" + Num(length),
      "tether.anchor.position=[" + Num(x_rear - dx) + ", 0.0, " + Num(z_root) + "]",
      "tether.anchor.rpy=[0.0, " + Num(-std::atan2(dz, dx)) + ", 0.0]"};
  for (const std::string& e : ExtraOverrides()) set.push_back(e);
  return capsim::sim::LoadScene(ColonPath(), set);
}

// Tether links that press on obstacle b (0 the floor, 1 the lumen: sim/world.cc) after the last step.
int LinksTouching(const capsim::sim::World& world, int b) {
  const auto* soft = world.tether().soft_contacts();
  if (!soft || b >= static_cast<int>(soft->obstacles().size())) return 0;
  int n = 0;
  for (int s = 0; s < static_cast<int>(soft->shapes().size()); ++s) {
    if (s == world.tether().capsule_contact_shape()) continue;
    if (soft->ForceOnObstacle(b, s).norm() > 0) ++n;
  }
  return n;
}

void BM_ColonStep(benchmark::State& state) {
  const int links = static_cast<int>(state.range(0));
  const Scene scene = ColonScene(links);
  capsim::sim::ArmModel arm;
  arm.chain = capsim::sim::LoadSceneChain(scene);
  capsim::sim::World world(scene, &arm);
  // settle for 0.5 s: the tether falls from its straight start onto the floor, the capsule is held
  // against the upper wall, and the contacts exist (the link positions no longer change after this)
  const int settle = static_cast<int>(std::lround(0.5 / scene.physics.dt));
  if (!capsim::bench::Settle(state, world, settle)) return;
  const int on_lumen = LinksTouching(world, 1), on_floor = LinksTouching(world, 0);
  capsim::bench::TimeSteps(state, world);
  // simulated seconds per second of CPU time: dt / step time
  state.counters["real_time_factor"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * scene.physics.dt, benchmark::Counter::kIsRate);
  // where the settled tether lies: links pressing on the lumen's wall and on the floor
  state.counters["links_on_lumen"] = on_lumen;
  state.counters["links_on_floor"] = on_floor;
}
// args: links (20 mm each)
BENCHMARK(BM_ColonStep)->Arg(25)->Arg(40)->Arg(80)->Unit(benchmark::kMicrosecond)->MinTime(0.2);

}  // namespace

BENCHMARK_MAIN();
